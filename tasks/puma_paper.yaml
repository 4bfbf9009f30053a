description: >
  The example of Korayem, Ghariblu and Basu (section 7) read literally: the shoulder at the
  paper's a1 = 0.40 m above the track and the task's z in world coordinates. This reading is
  infeasible at its end points: holding the bare arm at rest needs more than the shoulder's
  K1 = 30 N*m at both ends (31.5 N*m at the start, 40.6 N*m at the goal), so no trajectory
  can carry any payload. dlcc reports that diagnosis and exits with code 1.
  tasks/puma_shoulder_origin.yaml is the feasible reading.

xacro_args:
  shoulder_height: 0.40        # a1 of Table 1: the shoulder axis 0.40 m above the track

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
weights: {W: 1.0e4}            # eq 46, per m, rad or rad/s of end-state error; or a list, one per component
max_iterations: 300
initial_guess: joint_quintic    # or cartesian_line: the payload on a straight line (the paper's)
# transcription: rk4           # default; trapezoidal, or euler (the paper's eq 13)
# max_knots: 400               # default; a converged result that does not verify is solved again on
#                              # twice the knots, from itself, up to this many
# velocity_limits: false       # default; true also bounds each planned joint's speed by its URDF
#                              # velocity limit (the paper bounds speeds through the lines only)
