# A coarse certifying grid for problems whose objective costs a convex program per design
# (push-max: one LP per cell, ~3-6 ms): 21^3 cells (9,261 LPs) instead of 100^3 (10^6 LPs,
# about an hour), then 2 branches of 3^3 local grids, 20 iterations, one boundary line.
name: grid-coarse
backend: grid
description: >-
  Exhaustive 21^3 grid over (Px, Pz, Ry), then 2 branches of adaptive 3^3 local grids
  (20 iterations, step x0.5 / x2) with one feasibility-boundary bisection line per iteration.
options:
  resolution: 21
  chunk_size: 50000
  top_k: 2
  separation: 3
  points: 3
  iterations: 20
  boundary_lines: 1
  bisection_steps: 10
  shrink: 0.5
  grow: 2.0
  min_step_share: 1.0e-10
  near_optimal_gap: 1.0e-3
  max_design_variables: 3
