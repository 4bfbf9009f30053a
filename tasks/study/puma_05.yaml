description: 'Study task puma_05 (seed 1) on models/puma_track.urdf.xacro (shoulder_height 0): Cartesian ends, 3 joints planned, track 1.10 m in T = 2.518 s (bare-robot track bound 2.30 s); dynamics-limited: the ILP at selection carries 7.276 kg of the 8.168 kg static capacity.'
xacro_args:
  shoulder_height: 0.0
payload_frame: tool
knots: 50
actuators:
  track:
    K1: 40.62
    K2: 6.15
  waist:
    K1: 10.02
    K2: 1.75
  shoulder:
    K1: 30.0
    K2: 4.68
  elbow:
    K1: 6.67
    K2: 1.45
    bounded: false  # as in tasks/puma_dynamics.yaml: the elbow cannot hold the arm
limits:
  track:
  - 0.0
  - 2.0
  shoulder:
  - -2*pi/3
  - 2*pi/3
tolerances:
  eps1: 0.0001
  eps2: 0.001
  eps3: 0.001
weights:
  W: 1.0e4
max_iterations: 300
time: 2.518
joints:
  planned:
  - track
  - waist
  - shoulder
  prescribed:
    elbow:
      start: -2.4527
      goal: -2.1942
      profile: quintic
start:
  position:
  - 1.8303
  - 0.2287
  - 0.2462
  guess:
    track: 1.8635
    waist: -1.4266
    shoulder: 0.4724
goal:
  position:
  - 0.4812
  - 0.2177
  - 0.2846
  guess:
    track: 0.7635
    waist: -0.6568
    shoulder: 0.2001
