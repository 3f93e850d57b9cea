#!/usr/bin/env python3
"""Writes the N-robot example scenarios of this directory (docs/model.md §2.7,
§3.6, §3.8): a wedge of 5 on a circle, a line abreast of 8 that changes into a
column on a straight run, and a ring of 20 on a circle. Each robot starts off
its desired point by a fixed offset (a deterministic pattern, no randomness),
heading along the path.

    python3 examples/formations/make_formations.py   # rewrites the .yaml files
"""
import math
import pathlib

HERE = pathlib.Path(__file__).resolve().parent
PHI = "[0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]"  # the paper's robot


def offset(i):
    """A fixed start error of robot i: up to 0.4 m in x and y."""
    return 0.4 * math.sin(1.7 * i + 0.3), 0.4 * math.cos(2.3 * i + 0.1)


def number(v):
    text = f"{v:.6g}"
    return "0" if text == "-0" else text


def write(name, comment, reference, points, centroid, heading, psi, simulation):
    # The desired points at t = 0: c + P.x e_r + P.y e_f with e_f along the
    # heading theta_h (from +y toward +x) and e_r to its right.
    mx = sum(p[0] for p in points) / len(points)
    my = sum(p[1] for p in points) / len(points)
    ef = (math.sin(heading), math.cos(heading))
    er = (math.cos(heading), -math.sin(heading))
    lines = [f"# {line}" if line else "#" for line in comment]
    lines += ["robot:", "  a: 0.2", f"  phi: {PHI}", "  saturation: {u_max: 0.75, w_max: 1.745}",
              "reference:"]
    # The path's five keys, the shape, then its changes if any.
    lines += [f"  {line}" for line in reference[:5]]
    lines.append("  shape: [" + ", ".join(f"[{number(x)}, {number(y)}]" for x, y in points) + "]")
    lines += [f"  {line}" for line in reference[5:]]
    lines.append("initial:")
    for i, (x, y) in enumerate(points):
        px, py = x - mx, y - my
        dx, dy = offset(i)
        wx = centroid[0] + px * er[0] + py * ef[0] + dx
        wy = centroid[1] + px * er[1] + py * ef[1] + dy
        lines.append(f"  - {{x: {number(wx)}, y: {number(wy)}, psi: {number(psi)}}}")
    lines += ["simulation:"] + [f"  {line}" for line in simulation]
    lines += ["controller:", "  name: pd-smcv", ""]
    (HERE / name).write_text("\n".join(lines))


# A wedge of 5, robot 1 at the tip, on the paper's circle (radius 10 m).
write("wedge-5.yaml",
      ["A wedge of 5 robots (robot 1 at the tip) whose centroid tracks a circle",
       "of radius 10 m at 0.02 rad/s (0.2 m/s), pointing along the path.",
       "  build/formtune simulate examples/formations/wedge-5.yaml --controller all",
       "Written by make_formations.py."],
      ["type: circle", "center: [0, 0]", "radius: 10", "rate: 0.02", "theta: tangent"],
      [(0, 2), (-1.5, 0.5), (1.5, 0.5), (-3, -1), (3, -1)],
      (10.0, 0.0), 0.0, math.pi / 2, ["duration: 60"])

# A line abreast of 8 (1.5 m apart) that becomes a column (robot 1 in front)
# between 20 s and 35 s, on a straight run along +x at 0.2 m/s.
abreast = [(-5.25 + 1.5 * i, 0.0) for i in range(8)]
column = [(0.0, 5.25 - 1.5 * i) for i in range(8)]
write("line-abreast-8.yaml",
      ["A line abreast of 8 robots, 1.5 m apart, that changes into a column",
       "(robot 1 in front) between t = 20 s and 35 s, on a straight run along +x",
       "at 0.2 m/s. The shape moves along the C3 blend of docs/model.md §3.8.",
       "  build/formtune simulate examples/formations/line-abreast-8.yaml",
       "Written by make_formations.py."],
      ["type: line", "start: [0, 0]", "direction: [1, 0]", "speed: 0.2", "theta: tangent",
       "shape_changes:",
       "  - {time: 20, duration: 15, shape: [" +
       ", ".join(f"[{number(x)}, {number(y)}]" for x, y in column) + "]}"],
      abreast, (0.0, 0.0), math.pi / 2, 0.0, ["duration: 60"])

# A ring of 20, 1.5 m between neighbours, robot 1 in front, on a circle of 15 m.
radius = 1.5 / (2.0 * math.sin(math.pi / 20))
ring = [(radius * math.sin(2 * math.pi * i / 20), radius * math.cos(2 * math.pi * i / 20))
        for i in range(20)]
write("ring-20.yaml",
      ["A ring of 20 robots, 1.5 m between neighbours (radius 4.79 m), robot 1",
       "in front, whose centroid tracks a circle of radius 15 m at 0.015 rad/s.",
       "  build/formtune simulate examples/formations/ring-20.yaml",
       "Written by make_formations.py."],
      ["type: circle", "center: [0, 0]", "radius: 15", "rate: 0.015", "theta: tangent"],
      ring, (15.0, 0.0), 0.0, math.pi / 2, ["duration: 60"])
