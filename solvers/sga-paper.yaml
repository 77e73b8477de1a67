# The paper's simple GA (Choi & Hong 2008, Section III.1 and Table 3), as faithful as the paper
# allows. The paper does not give the bits per variable, the penalty's form or the seed: the
# bits are chosen here (16 per variable: Px steps 2.3 um, Pz 3.1 um, Ry 0.00046 deg), the
# penalty is the backend's documented multiplicative one (posture_opt/backends/ga.py).
# Raw-fitness roulette has almost no selection pressure when all fitnesses are close (case 2:
# f = 1/(1+F) lies within 0.91..0.95): kept, because it is what the paper describes.
name: sga-paper
backend: ga
description: >-
  The paper's simple GA (Table 3): population 100, 300 generations, binary coding (16 bits per
  variable), roulette wheel on the raw penalized fitness, one-point crossover Pc = 0.8, bit-flip
  mutation Pm = 0.01 per bit, elitism (the last generation's best replaces the weakest when lost).
options:
  population: 100
  generations: 300
  coding: binary
  bits_per_variable: 16        # not in the paper: chosen here
  selection: roulette
  crossover: one_point
  cx_probability: 0.8          # Pc
  mutation: flip_bit
  mutation_probability: 0.01   # Pm, per bit
  fitness: penalty             # roulette on the raw, positive, penalized fitness
  penalty:
    torque_weight: 10.0        # f = m(F) / (1 + 10 * summed torque-ratio excess)
    ik_weight: 100.0           # IK failure: f = 1e-6 / (1 + 100 * IK violation)
    floor: 1.0e-6
  elitism: paper
  progress: true
