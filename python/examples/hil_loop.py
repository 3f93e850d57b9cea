"""A hardware-in-the-loop style loop (docs/python.md): the sampled controller
commands the simulated robots one sample at a time. With real robots,
plant.state would be their measured [x y psi u w] and plant.advance() the
wait for the next sample while they execute U_ref."""
import formtune

scenario = formtune.scenario_dict("paper-exp1")
scenario["simulation"]["sample_time"] = 0.1
controller = formtune.SampledController(scenario)   # Ts from the scenario
plant = formtune.SampledPlant(scenario)

ts, duration = 0.1, scenario["simulation"]["duration"]
n = round(duration / ts)
for k in range(n):
    u_ref = controller.step(k * ts, plant.state)       # (6,) command, held for one sample
    if not controller.ok:
        raise SystemExit(controller.failure_reason)
    if plant.advance(u_ref, duration if k + 1 == n else (k + 1) * ts) != "ok":
        raise SystemExit(plant.message)

print("loop     ISE", {q: f"{v:.6g}" for q, v in plant.metrics["ise"].items()})
print("simulate ISE", {q: f"{v:.6g}" for q, v in formtune.simulate(scenario).ise.items()})
print("robot 1 at t =", plant.time, ":", plant.state[0].round(4))
