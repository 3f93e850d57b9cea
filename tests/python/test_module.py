"""The module itself: its version, its namespace, and scenario_dict's paths."""

import inspect
import re
import shutil
import subprocess
import sys

import formtune
from conftest import SOURCE_DIR, write_yaml


def cmake_version():
    """The VERSION of project(formtune ...) in CMakeLists.txt."""
    text = (SOURCE_DIR / "CMakeLists.txt").read_text()
    match = re.search(r"^project\(formtune VERSION ([0-9.]+) ", text, re.MULTILINE)
    assert match, "CMakeLists.txt has no project(formtune VERSION ...)"
    return match.group(1)


def test_version_is_the_projects_as_the_program_prints_it(program):
    assert isinstance(formtune.__version__, str)
    assert formtune.__version__ == cmake_version()
    status, out, err = program.run("--version")
    assert status == 0, err
    assert out.strip() == f"formtune {formtune.__version__}"


def test_the_package_metadata_takes_the_version_from_cmake():
    # pyproject.toml names no version of its own; setup.py gives CMake's.
    pyproject = (SOURCE_DIR / "pyproject.toml").read_text()
    assert not re.search(r"^version\s*=", pyproject, re.MULTILINE)
    assert re.search(r'^dynamic = \["version"\]$', pyproject, re.MULTILINE)
    p = subprocess.run([sys.executable, "setup.py", "--version"], cwd=SOURCE_DIR,
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip().splitlines()[-1] == cmake_version()


def test_the_namespace_is_the_api():
    public = {name for name in dir(formtune) if not name.startswith("_")}
    assert public == set(formtune.__all__)
    for leaked in ("np", "os", "math", "Any", "Optional", "Union", "Mapping", "Callable",
                   "Iterable", "Sequence", "PathLike", "annotations"):
        assert not hasattr(formtune, leaked), leaked
    assert len(formtune.__all__) == len(set(formtune.__all__))
    for name in formtune.__all__:
        assert hasattr(formtune, name), name
    # The annotations still read as written (strings; the names exist for type checkers).
    assert "Optional[int]" in str(inspect.signature(formtune.tune))


def test_star_import_gives_the_api_only():
    namespace = {}
    exec("from formtune import *", namespace)
    assert set(namespace) - {"__builtins__"} == set(formtune.__all__)


def test_scenario_dict_resolves_relative_paths_against_the_files_directory(tmp_path, monkeypatch):
    # runs/a/s.yaml reads its controller file, robot file and waypoints beside
    # it (and one through ..); the dict, whose paths are relative to the
    # current directory, must name the same files and simulate the same run.
    here = tmp_path / "runs" / "a"
    (tmp_path / "runs" / "common").mkdir(parents=True)
    here.mkdir(parents=True)
    shutil.copy(SOURCE_DIR / "tuning" / "paper-identified-robot.yaml", here / "robot.yaml")
    shutil.copy(SOURCE_DIR / "tuning" / "paper-identified-robot.yaml",
                tmp_path / "runs" / "common" / "model.yaml")
    shutil.copy(SOURCE_DIR / "examples" / "paths" / "survey.csv", here / "survey.csv")
    (here / "tuned.yaml").write_text(
        "cascade: pd\na: 0.2\nphi_model: {from: robot.yaml}\n"
        "saturation: {u_max: 0.75, w_max: 1.745}\ngains: {k1: [2, 2, 2, 2, 2, 2]}\n")
    scenario = formtune.scenario_dict(SOURCE_DIR / "examples" / "paths" / "survey.yaml")
    scenario["robot"]["phi"] = {"from": "robot.yaml"}
    scenario["robot"]["phi_model"] = {"from": "../common/model.yaml"}
    scenario["reference"]["file"] = "survey.csv"
    scenario["simulation"]["duration"] = 5
    scenario["controller"] = {"from": "tuned.yaml"}
    write_yaml(here / "s.yaml", scenario)

    monkeypatch.chdir(tmp_path)
    d = formtune.scenario_dict("runs/a/s.yaml")
    assert d["robot"]["phi"] == {"from": "runs/a/robot.yaml"}
    assert d["robot"]["phi_model"] == {"from": "runs/common/model.yaml"}
    assert d["reference"]["file"] == "runs/a/survey.csv"
    assert d["controller"] == {"from": "runs/a/tuned.yaml"}
    assert formtune.simulate(d).to_json() == formtune.simulate("runs/a/s.yaml").to_json()

    # From the file's own directory the paths are as written; absolute ones are kept.
    monkeypatch.chdir(here)
    assert formtune.scenario_dict("s.yaml")["controller"] == {"from": "tuned.yaml"}
    scenario["controller"] = {"from": str(here / "tuned.yaml")}
    write_yaml(here / "absolute.yaml", scenario)
    monkeypatch.chdir(tmp_path)
    d = formtune.scenario_dict("runs/a/absolute.yaml")
    assert d["controller"] == {"from": str(here / "tuned.yaml")}
    assert d["robot"]["phi"] == {"from": "runs/a/robot.yaml"}
