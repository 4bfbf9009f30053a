description: >
  A UR5 on a 3 m linear track (models/ur5_track.urdf.xacro, seven joints) carries a load at its
  flange (ee_link) from beside the track near its start, (0.6, 0.4, 0.4) m, to the other side
  of the track 1.6 m further on, (2.2, -0.3, 0.6) m, in T = 2 s. The track, the shoulder pan and
  the shoulder lift are planned (three joints for the three Cartesian coordinates); the elbow
  resolves the redundancy along a quintic profile from 1.2 to 0.8 rad, the first wrist joint
  from -1.0 to -0.6 rad, and the other two wrist joints are held, so the augmented Jacobian is
  7x7. K1 and K2 are the URDF's effort and effort/velocity (150 N*m and 47.6 N*m*s/rad for the
  large joints, 400 N and 200 N*s/m for the track). The shoulder lift holds 19.15 kg at rest at
  the start and 21.37 kg at the goal; the quintic joint-space guess carries 16.65 kg, and the
  ILP reaches the start's static capacity (19.15 kg) in about ten iterations: the statics decide.
  The prescribed joints follow their profiles with the torque they need; their torque-speed lines
  are bounded in the LP too, and here they stay well inside (the elbow up to 110 N*m of 150, the
  first wrist joint up to 11 N*m of 28; trajectory.csv lists them), so they do not bind.

payload_frame: ee_link         # the tool flange
time: 2.0                      # T [s]
knots: 50                      # m of eq 13

joints:
  planned: [track, shoulder_pan_joint, shoulder_lift_joint]
  prescribed:
    # eq 6: the redundancy variables follow rest-to-rest profiles [rad].
    elbow_joint: {start: 1.2, goal: 0.8, profile: quintic}
    wrist_1_joint: {start: -1.0, goal: -0.6, profile: quintic}
    wrist_2_joint: {start: "-pi/2", goal: "-pi/2"}
    wrist_3_joint: {start: 0.0, goal: 0.0}

start:
  position: [0.6, 0.4, 0.4]    # [m]
  guess: {track: 0.2, shoulder_pan_joint: 0.3, shoulder_lift_joint: -0.8}   # upper arm raised
goal:
  position: [2.2, -0.3, 0.6]
  guess: {track: 1.8, shoulder_pan_joint: -0.5, shoulder_lift_joint: -0.8}

actuators:                     # eq 36-37, K1 [N or N*m], K2 [N*s/m or N*m*s/rad]: effort, effort/velocity
  track:               {K1: 400.0, K2: 200.0}
  shoulder_pan_joint:  {K1: 150.0, K2: 47.62}
  shoulder_lift_joint: {K1: 150.0, K2: 47.62}
  elbow_joint:         {K1: 150.0, K2: 47.62}
  wrist_1_joint:       {K1: 28.0,  K2: 8.75}
  wrist_2_joint:       {K1: 28.0,  K2: 8.75}
  wrist_3_joint:       {K1: 28.0,  K2: 8.75}

limits:                        # eq 29
  track: [0.0, 3.0]
  shoulder_lift_joint: ["-pi", "0"]   # the upper arm stays above the horizontal

tolerances: {eps1: 1.0e-4, eps2: 1.0e-3, eps3: 1.0e-3}
weights: {W: 1.0e4}            # eq 46, per m, rad or rad/s of end-state error
