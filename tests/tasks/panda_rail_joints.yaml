description: >
  models/panda_rail.urdf in joint space: all eight joints planned, the carriage 1 m along the
  rail while the arm swings its first joint and lowers its elbow, rest to rest in 3 s.
payload_frame: panda_hand_tcp
time: 3.0
knots: 20
joints:
  planned: [rail, panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6,
            panda_joint7]
start:
  joints: {rail: 0.5, panda_joint1: -0.5, panda_joint2: -0.785, panda_joint3: 0.0, panda_joint4: -2.356,
           panda_joint5: 0.0, panda_joint6: 1.571, panda_joint7: 0.785}
goal:
  joints: {rail: 1.5, panda_joint1: 0.5, panda_joint2: -0.3, panda_joint3: 0.0, panda_joint4: -1.9,
           panda_joint5: 0.0, panda_joint6: 1.571, panda_joint7: 0.785}
