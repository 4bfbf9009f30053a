description: 'Study task puma_01 (seed 1) on models/puma_track.urdf.xacro (shoulder_height 0): Cartesian ends, 3 joints planned, track 1.10 m in T = 2.473 s (bare-robot track bound 2.22 s); dynamics-limited: the ILP at selection carries 10.751 kg of the 29.547 kg static capacity.'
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
time: 2.473
joints:
  planned:
  - track
  - waist
  - shoulder
  prescribed:
    elbow:
      start: -2.2977
      goal: -2.2846
      profile: quintic
start:
  position:
  - 0.6778
  - 0.1721
  - 0.3716
  guess:
    track: 0.6832
    waist: -1.5393
    shoulder: 0.7149
goal:
  position:
  - 1.8605
  - 0.0381
  - 0.4065
  guess:
    track: 1.7832
    waist: -2.684
    shoulder: 0.9335
