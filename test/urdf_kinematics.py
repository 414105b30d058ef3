"""Forward kinematics of a URDF read by urdf_parser_py (ROS's parser), for the tests."""

import numpy as np
from urdf_parser_py.urdf import URDF


def _rotation(rpy):
    r, p, y = rpy
    rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
    ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
    return rz @ ry @ rx   # URDF: fixed-axis roll, then pitch, then yaw


def _about(axis, angle):
    """Rodrigues' rotation about a unit axis."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def _transform(rotation=np.eye(3), translation=(0.0, 0.0, 0.0)):
    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = translation
    return t


class Kinematics:
    """A parsed URDF: each link's pose in the root frame at given joint positions."""

    def __init__(self, text: str):
        self.robot = URDF.from_xml_string(text)
        self.root = self.robot.get_root()
        self.parent_joint = {j.child: j for j in self.robot.joints}

    def moving_joints(self):
        """Return the names of the joints that are not fixed."""
        return [j.name for j in self.robot.joints if j.type != 'fixed']

    def pose(self, link, positions):
        """Return the 4 x 4 pose of `link` in the root frame; `positions`: joint name -> value."""
        chain = []
        while link != self.root:
            joint = self.parent_joint[link]
            chain.append(joint)
            link = joint.parent
        t = np.eye(4)
        for joint in reversed(chain):
            origin = joint.origin
            t = t @ _transform(_rotation(origin.rpy), origin.xyz)
            q = positions.get(joint.name, 0.0)
            if joint.type == 'prismatic':
                t = t @ _transform(translation=q * np.asarray(joint.axis, float))
            elif joint.type in ('revolute', 'continuous'):
                t = t @ _transform(_about(joint.axis, q))
        return t


def roll_of(pose) -> float:
    """Return the roll (about x) of a pose that turns only about x."""
    return float(np.arctan2(pose[2, 1], pose[1, 1]))
