"""A real-time loop: the box rises in small steps and po.Resolver re-solves from its last answer
(IPOPT warm-started, primal and multipliers, one compiled solver). Each warm answer is checked
against a cold po.solve of the same problem."""

import time

import posture_opt as po

problem = po.load_problem("case1-box")
resolver = po.Resolver(problem, "ipopt")
worst = 0.0
print("box height [m]  F           warm [ms]")
for height_m in (0.70, 0.705, 0.71, 0.715, 0.72):
    t0 = time.perf_counter()
    warm = resolver.resolve(box_height_m=height_m)
    ms = 1e3 * (time.perf_counter() - t0)
    cold = po.solve(problem.with_params(box_height_m=height_m), "ipopt", seed=0)
    worst = max(worst, abs(warm.objective_value - cold.objective_value))
    print(f"{height_m:14.3f}  {warm.objective_value:.6f}  {ms:9.1f}")
print(f"check: warm and cold answers agree to 1e-6: {worst < 1e-6}")
