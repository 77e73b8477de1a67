# The certifying grid (posture_opt/backends/grid.py): the whole design box at `resolution`
# points per variable through the batch path, then an adaptive local-grid polish
# (derivative-free, independent of IPOPT) of the top_k best cells, kept `separation` cells
# apart so that a set of optima is polished along its extent.
name: grid
backend: grid
description: >-
  Exhaustive 40^3 grid over (Px, Pz, Ry) in chunks of 50k, then 8 branches of adaptive
  5^3 local grids (step x2 on progress at the edge, x0.5 otherwise) with bisection onto the
  feasibility boundary, down to 1e-13 of the box.
options:
  resolution: 40           # points per design variable, both bounds included (or a list, one per variable)
  chunk_size: 50000        # designs per batched evaluation call
  top_k: 8                 # polished branches
  separation: 3            # min distance between their starting cells [cells, Chebyshev]
  points: 5                # local grid points per variable in one polish iteration
  iterations: 60           # polish iterations at most
  boundary_lines: 5        # feasibility-boundary pairs bisected per branch and iteration (0: no projection)
  bisection_steps: 20
  shrink: 0.5
  grow: 2.0
  min_step_share: 1.0e-13  # a branch stops when its step falls below this share of the box
  near_optimal_gap: 1.0e-3 # "near optimal": within this share of F_best - F_initial
  max_design_variables: 3  # the grid certifies up to 3 variables; raise to grid more (cost grows as resolution^n)
