"""What bad input and a failed run look like from Python (docs/python.md)."""
import formtune

scenario = formtune.scenario_dict("paper-exp1")
scenario["controller"]["gains"]["kV"] = [1.0, 2.0, 3.0]
try:
    formtune.simulate(scenario)
except formtune.InputError as e:
    print("InputError:", e)

# Three collinear robots: a degenerate formation at t = 0, reported as a status.
scenario = formtune.scenario_dict("paper-exp1")
scenario["initial"] = [{"x": float(i), "y": 0.0, "psi": 0.0} for i in range(3)]
result = formtune.simulate(scenario)
print(result.status, "|", result.message)
print(result)
