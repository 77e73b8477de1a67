"""The README's quickstart: paper case 1 (the rate of remaining torque), one posture, then IPOPT."""

import posture_opt as po

problem = po.load_problem("paper-case1")  # a shipped problem by name, or your YAML's path
start = po.evaluate(problem, {"Px": 0.075, "Pz": 0.75, "Ry": 0.0})  # one posture: m, deg
print(f"initial: F = {start['objective']['value']:.4f}, feasible: {start['feasible']}")
result = po.solve(problem, "ipopt", seed=0)  # a shipped solver profile by name, or a path
print(result)
knee = result.joints["r_knee_pitch"]
print(f"{result.status}: F = {result.objective_value:.4f}; right knee {knee['angle_deg']:.1f} deg, "
      f"{knee['torque_Nm']:.1f} of {knee['torque_max_Nm']:.0f} Nm")
