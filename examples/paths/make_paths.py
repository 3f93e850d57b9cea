#!/usr/bin/python3
"""Writes the example waypoint files of this directory (run from anywhere;
the files are committed, this script is their provenance).

survey.csv   a lawnmower survey leg for the paper's three robots: from their
             centroid (10.5, 1/3) 8 m north, a half turn of radius 2 m to the
             east, 8 m south, at 0.2 m/s; one row a second, with times
             (t, x, y), 0 to 111 s.
planner.csv  the same robots' centroid through an S-bend as a path planner
             gives it: points (x, y) about 0.5 m apart and no times
             (the scenario sets the speed).
"""
import math
import pathlib

HERE = pathlib.Path(__file__).resolve().parent
START = (10.5, 1.0 / 3.0)
SPEED = 0.2      # m/s
LEG = 8.0        # m
TURN_RADIUS = 2.0  # m


def survey_point(s):
    """The survey's point at arc length s [m] (north leg, half turn, south leg)."""
    x0, y0 = START
    if s <= LEG:
        return x0, y0 + s
    turn = math.pi * TURN_RADIUS
    if s <= LEG + turn:
        a = (s - LEG) / TURN_RADIUS  # 0 .. pi, clockwise around (x0 + R, y0 + LEG)
        return x0 + TURN_RADIUS - TURN_RADIUS * math.cos(a), y0 + LEG + TURN_RADIUS * math.sin(a)
    return x0 + 2 * TURN_RADIUS, y0 + LEG - (s - LEG - turn)


def write(name, header, rows, comment):
    with open(HERE / name, "w") as f:
        f.write("# " + comment + "\n# written by examples/paths/make_paths.py\n")
        f.write(header + "\n")
        for row in rows:
            f.write(",".join("%.6f" % v for v in row) + "\n")


def main():
    length = 2 * LEG + math.pi * TURN_RADIUS
    seconds = int(length / SPEED)  # 111 s
    write("survey.csv", "t,x,y",
          [(t, *survey_point(SPEED * t)) for t in range(seconds + 1)],
          "a lawnmower survey leg at 0.2 m/s, one row a second")
    points = []
    for i in range(41):  # y from 1/3 to 20 1/3 m, x an S of amplitude 3 m
        y = START[1] + 0.5 * i
        points.append((START[0] + 3.0 * math.sin(math.pi * (y - START[1]) / 20.0) ** 2, y))
    write("planner.csv", "x,y", points, "an S-bend from a path planner: points, no times")


if __name__ == "__main__":
    main()
