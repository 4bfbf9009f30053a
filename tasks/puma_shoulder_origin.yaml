description: >
  The feasible reading of the paper's example (Korayem, Ghariblu and Basu, section 7): the
  task's z is measured from the shoulder axis (shoulder_height 0), everything else as printed.
  On the branch with the arm reaching back over the track (shoulder about +29 deg at the start,
  -5 deg at the goal) both rest states can be held: the static capacity is 18.05 kg at the
  start and 2.864 kg at the goal, and the goal's statics bound the payload. The paper reports
  1.17 kg -> 4.38 kg, which cannot be reproduced from what it prints (DESIGN.md). A quintic
  joint-space guess already exceeds the track's bound by 7.2 N with no payload; the ILP starts
  from it and repairs it.

xacro_args:
  shoulder_height: 0.0         # z is measured from the shoulder axis

payload_frame: tool            # the end of the forearm
time: 2.4                      # T [s]
knots: 50                      # m of eq 13

joints:
  planned: [track, waist, shoulder]
  prescribed:
    # eq 50: the elbow angle beta = pi + theta2 goes from pi/4 to 2*pi/5; it resolves the
    # one degree of redundancy (n = 4 joints, 3 Cartesian coordinates).
    elbow: {start: "pi/4 - pi", goal: "2*pi/5 - pi", profile: quintic}

start:
  position: [0.5, 0.2, 0.3]    # [m]
  guess: {track: 0.6, waist: -1.0, shoulder: 0.5}   # the branch reaching back over the track
goal:
  position: [1.3, 0.4, 0.3]
  guess: {track: 1.6, waist: -0.9, shoulder: -0.1}

actuators:                     # eq 36-37, K1 [N or N*m], K2 [N*s/m or N*m*s/rad]
  track:    {K1: 40.62, K2: 6.15}
  waist:    {K1: 10.02, K2: 1.75}
  shoulder: {K1: 30.0,  K2: 4.68}
  # The paper bounds only the planned joints (eq 36-37); its elbow's K1 of 6.67 N*m cannot
  # hold the arm (it needs more at rest), so the elbow's line is reported but not enforced.
  elbow:    {K1: 6.67,  K2: 1.45, bounded: false}

limits:                        # eq 29 (these are also the model's)
  track: [0.0, 2.0]
  shoulder: ["-2*pi/3", "2*pi/3"]

tolerances: {eps1: 1.0e-4, eps2: 1.0e-3, eps3: 1.0e-3}
weights: {W: 1.0e4}            # eq 46, per m, rad or rad/s of end-state error
max_iterations: 300
initial_guess: joint_quintic    # or cartesian_line: the payload on a straight line (the paper's)
# transcription: rk4           # default; trapezoidal, or euler (the paper's eq 13)
