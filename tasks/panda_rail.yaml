description: >
  A Franka Panda (example-robot-data, stock) on a 3 m rail (models/panda_rail.urdf, eight
  joints) picks a load from a table beside the rail, 0.45 m above the floor, with its gripper
  pointing straight down, and sets it on a shelf 1.3 m further along the rail at 0.65 m, the
  gripper still pointing down but free to turn about the vertical, in T = 2.5 s. Every joint is
  planned and every joint is bounded by its torque-speed line (K1 = the URDF's effort, K2 =
  effort / velocity). The ends are poses of the load, so the eight joint values at each end are
  the optimizer's to choose: the inverse kinematics only gives the initial guess (the
  configuration on the pose that holds the most at rest, near the guesses below).

payload_frame: panda_hand_tcp   # between the fingertips
time: 2.5                       # T [s]
knots: 30                       # m of eq 13

joints:
  planned: [rail, panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6,
            panda_joint7]

start:
  position: [0.8, -0.15, 0.45]          # [m], on the table
  orientation: {rpy: ["pi", 0, "-pi/6"]} # gripper down, fingers turned 30 deg
  guess: {rail: 0.5, panda_joint1: -0.5, panda_joint2: -0.3, panda_joint3: 0.0, panda_joint4: -2.4,
          panda_joint5: 0.0, panda_joint6: 2.1, panda_joint7: 0.3}
goal:
  position: [2.1, 0.2, 0.65]            # on the shelf
  orientation: {axis: z, along: [0, 0, -1]}   # gripper down, any turn about the vertical
  guess: {rail: 1.8, panda_joint1: 0.5, panda_joint2: -0.3, panda_joint3: 0.0, panda_joint4: -1.9,
          panda_joint5: 0.0, panda_joint6: 1.6, panda_joint7: 0.8}
