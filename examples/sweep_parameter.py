"""A sweep of one parameter by hand: paper case 1 against a box moved up and down.

problems/case1-box.yaml writes the palms' targets as $box_distance_m and $box_height_m;
``with_params`` gives a new problem for each height without compiling anything again. At the
default height the problem is paper-case1 itself, so its optimum must be paper-case1's.
(``posture-opt sweep`` does the same over a grid of values, in parallel, on Dask.)"""

import posture_opt as po

problem = po.load_problem("case1-box")
default_m = problem.param_dict["box_height_m"]  # the file's value, 0.7085786438 m
print("box height [m]  status   F")
answers = {}
for height_m in (0.68, default_m, 0.74):
    result = po.solve(problem.with_params(box_height_m=height_m), "ipopt", seed=0)
    answers[height_m] = result.objective_value
    print(f"{height_m:14.4f}  {result.status:7s}  {result.objective_value:.6f}")

paper = po.solve("paper-case1", "ipopt", seed=0).objective_value
print(f"check: the default height gives paper-case1's optimum: {abs(answers[default_m] - paper) < 1e-9}")
