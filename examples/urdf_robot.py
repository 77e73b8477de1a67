"""A URDF robot, evaluated: the paper's humanoid as URDF (problems/robots/humanoid18.urdf, the
export of humanoid18.yaml, read through its wrapper humanoid18-urdf.yaml by yourdfpy: the urdf
extra) gives the paper's Table 2 torques at the initial posture, as the YAML robot does.

The problem is paper-initial's, built from a dict with only ``robot`` changed."""

import numpy as np
import yaml

import posture_opt as po
from posture_opt.config import shipped

path = shipped.named("problem", "paper-initial")
data = yaml.safe_load(path.read_text())
yaml_robot = po.problem_from_dict(data, base_dir=path.parent)
urdf_robot = po.problem_from_dict({**data, "robot": "robots/humanoid18-urdf.yaml"}, base_dir=path.parent)

pose = {"Px": 0.075, "Pz": 0.75, "Ry": 0.0}
a, b = po.evaluate(yaml_robot, pose), po.evaluate(urdf_robot, pose)
print(f"{'joint':18s} {'YAML [Nm]':>10s} {'URDF [Nm]':>10s}")
for ja, jb in zip(a["joints"], b["joints"]):
    print(f"{ja['name']:18s} {ja['torque_Nm']:10.4f} {jb['torque_Nm']:10.4f}")
gap = np.max(np.abs([ja["torque_Nm"] - jb["torque_Nm"] for ja, jb in zip(a["joints"], b["joints"])]))
print(f"check: the URDF robot gives the YAML robot's torques: {gap < 1e-9}")
