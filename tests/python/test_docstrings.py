"""Every public function, class, method and property of formtune has a docstring.

help(formtune.X) is the reference docs/python.md promises; a compiled method
or property without one would show only its signature (or nothing).
"""

import inspect
import re

import formtune


def public_objects():
    """(name, object) of the package's public functions and classes: __all__,
    and any other public name defined by formtune itself (not an import)."""
    names = set(formtune.__all__)
    for name, value in vars(formtune).items():
        if not name.startswith("_") and (inspect.isfunction(value) or inspect.isclass(value)):
            if getattr(value, "__module__", "").startswith("formtune"):
                names.add(name)
    for name in sorted(names):
        value = getattr(formtune, name)
        if inspect.isfunction(value) or inspect.isclass(value) or inspect.isbuiltin(value):
            yield name, value


def members(cls):
    """The class's own public methods and properties (not inherited ones)."""
    for name, member in vars(cls).items():
        if name.startswith("_"):
            continue
        if isinstance(member, (property, staticmethod, classmethod)) or callable(member) or \
                hasattr(type(member), "__get__"):
            yield name, member


def text_of(name, doc):
    """The docstring without the signature lines pybind11 puts first."""
    if not doc:
        return ""
    lines = [line for line in doc.strip().splitlines()
             if not re.match(rf"^\s*(\d+\. )?{re.escape(name)}\(.*\)( -> .*)?$", line)
             and line.strip() != "Overloaded function."]
    return "\n".join(lines).strip()


def test_every_public_object_has_a_docstring():
    missing = []
    checked = 0
    for name, value in public_objects():
        checked += 1
        if not text_of(name, value.__doc__):
            missing.append(name)
        if inspect.isclass(value):
            for member_name, member in members(value):
                checked += 1
                doc = member.__func__.__doc__ if isinstance(member, (staticmethod, classmethod)) else member.__doc__
                if not text_of(member_name, doc):
                    missing.append(f"{name}.{member_name}")
    assert checked > 40
    assert missing == [], f"without a docstring: {', '.join(missing)}"


def test_the_walk_sees_compiled_properties():
    """The walk covers what pybind11 defines (properties of the compiled classes, the exceptions)."""
    names = {name for name, _ in public_objects()}
    assert {"InputError", "RunFailure", "SimulationResult", "simulate"} <= names
    assert "ok" in dict(members(formtune.SimulationResult))
    if hasattr(formtune, "SampledPlant"):
        assert {"SampledController", "SampledPlant"} <= names
        assert {"ok", "status", "time", "restarts"} <= set(dict(members(formtune.SampledPlant)))
        assert {"ok", "z_F", "z_V", "sample_time", "step"} <= set(dict(members(formtune.SampledController)))
