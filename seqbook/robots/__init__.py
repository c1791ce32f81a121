"""Robots and their worlds, in numpy (and pymunk for the mobile robot); no network, no tutor.

================================  ==========================================================
``seqbook.robots.humanoid``        the small humanoid at its table: kinematics, IK, gaze,
                                   events and ``HumanoidWorld`` (B worlds at once)
``seqbook.robots.mobile``          the mobile robot and the T-junction maze (pymunk)
``seqbook.robots.mobile_batch``    the maze's numpy twin: ``BatchMaze``, ``MazeRobots``
``seqbook.robots.mobile_objects``  the objects scene of Tani (2014, §III-B)
``seqbook.robots.controllers``     B CTRNN controllers for the mobile robot (masks, clamps)
``seqbook.robots.puma560``         the PUMA 560 arm: kinematics, IK and dynamics
================================  ==========================================================
"""
