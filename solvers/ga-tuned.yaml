# A DEAP GA tuned for this problem (not the paper's): real coding on the unit box, bounded SBX
# crossover and polynomial mutation, 3-way tournaments under Deb's feasibility-first rules
# (lexicographic fitness (-violation, objective)), and elites. The constrained optima lie on
# the IK reach boundary (case 3: arms straight), which feasibility-first approaches from both sides.
name: ga-tuned
backend: ga
description: >-
  Tuned DEAP GA: real coding, SBX + polynomial mutation, 3-way tournament selection with Deb's
  feasibility-first comparison, 2 elites, the mutation index 100 -> 200 over the run; 9,060 evaluations.
options:
  population: 60
  generations: 150
  coding: real
  selection: tournament
  tournament_size: 3
  crossover: sbx
  cx_probability: 0.9
  cx_eta: 50.0                 # large distribution indices keep children near their parents:
  mutation: polynomial
  mutation_probability: 0.34   # per gene: about one of the three genes per child
  mut_eta: 100.0               # the fine steps the straight-arm ridge of case 3 needs,
  mut_eta_final: 200.0         # finer still by the last generation (geometric from mut_eta): case 3's
                               # 10-seed gaps as 54b22fd's or better (reports/bench/ga-gaps.md)
  fitness: feasibility_first
  penalty:
    torque_weight: 1.0
    ik_weight: 1.0
  elitism: elites
  n_elites: 2
  progress: true
