description: >
  A UR5 on a 3 m linear track (models/ur5_track.urdf.xacro, seven joints) carries a load at its
  flange (ee_link) from beside the track near its start, (0.6, 0.4, 0.4) m, to the other side
  of the track 1.6 m further on, (2.2, -0.3, 0.6) m, in T = 2 s. All seven joints are planned
  and bounded by their torque-speed lines (K1 and K2 are the URDF's effort and effort/velocity:
  150 N*m and 47.6 N*m*s/rad for the large joints, 28 N*m and 8.75 for the wrist, 400 N and
  200 N*s/m for the track). The ends are positions only, so four joints of redundancy at each
  end are the optimizer's: the initial guess takes, near the guesses below, the configuration on
  each end point that holds the most at rest (39.2 kg at the start), and the iteration carries
  the load up to it. tasks/ur5_track_prescribed.yaml is the same move with three planned joints
  and the elbow and first wrist joint on prescribed profiles (eq 6), as in the paper.

payload_frame: ee_link         # the tool flange
time: 2.0                      # T [s]
knots: 50                      # m of eq 13

joints:
  planned: [track, shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint,
            wrist_3_joint]

start:
  position: [0.6, 0.4, 0.4]    # [m]
  guess: {track: 0.2, shoulder_pan_joint: 0.3, shoulder_lift_joint: -0.8, elbow_joint: 1.2,
          wrist_1_joint: -1.0, wrist_2_joint: "-pi/2"}    # upper arm raised
goal:
  position: [2.2, -0.3, 0.6]
  guess: {track: 1.8, shoulder_pan_joint: -0.5, shoulder_lift_joint: -0.8, elbow_joint: 0.8,
          wrist_1_joint: -0.6, wrist_2_joint: "-pi/2"}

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
