description: >
  The paper's robot in the feasible reading (z from the shoulder) on a task where the dynamics,
  not the statics, decide the payload: the same start as the paper, the goal 0.8 m further along
  the track at the same height and side (1.3, 0.2, 0.3) m, the elbow held at beta = pi/4, and
  T = 2.2 s. Both rest states hold 18.05 kg; the track's 40.62 N, which must accelerate the
  whole robot and the load, limits the payload to about 15 kg.

xacro_args:
  shoulder_height: 0.0         # z is measured from the shoulder axis

payload_frame: tool            # the end of the forearm
time: 2.2                      # T [s]
knots: 50                      # m of eq 13

joints:
  planned: [track, waist, shoulder]
  prescribed:
    # eq 50: the elbow angle beta = pi + theta2 goes from pi/4 to 2*pi/5; it resolves the
    # one degree of redundancy (n = 4 joints, 3 Cartesian coordinates).
    elbow: {start: "pi/4 - pi", goal: "pi/4 - pi", profile: quintic}

start:
  position: [0.5, 0.2, 0.3]    # [m]
  guess: {track: 0.6, waist: -1.0, shoulder: 0.5}   # the branch reaching back over the track
goal:
  position: [1.3, 0.2, 0.3]
  guess: {track: 1.4, waist: -1.0, shoulder: 0.5}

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
