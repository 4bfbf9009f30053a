description: >
  TIAGo (example-robot-data's stock tiago_no_hand.urdf, its meshes and its own wheels) takes a
  load from a table to a shelf: its differential drive rolls 2 m forward and turns 90 degrees on
  the way while the arm lifts the load, in T = 6 s. The base is a diff_drive: x, y and yaw are
  planned, driven only by the two wheels (radius 0.0985 m and track 0.4044 m read from the URDF:
  the wheel links' collision cylinders and the wheel joints' positions), which roll without slip
  (eq 3); their torque-speed lines come from the URDF's effort (6 N*m) and velocity (10.15 rad/s,
  so about 1 m/s of the base). The seven arm joints are planned, the torso is locked at 0.15 m,
  the head held. Solve it with
  dlcc solve example-robot-data/robots/tiago_description/robots/tiago_no_hand.urdf tasks/tiago_table_shelf.yaml

payload_frame: arm_tool_link
time: 6.0                      # T [s]
knots: 40

base:
  kind: diff_drive             # wheels, radius and track from the URDF
  # wheels: [wheel_right_joint, wheel_left_joint]; radius: 0.0985; track: 0.4044 would say the same

joints:
  planned: [arm_1_joint, arm_2_joint, arm_3_joint, arm_4_joint, arm_5_joint, arm_6_joint, arm_7_joint]
  locked: {torso_lift_joint: 0.15}

start:                         # at the table: the base at the origin, the arm reaching forward
  joints: {base_x: 0, base_y: 0, base_yaw: 0, arm_1_joint: 0.5, arm_2_joint: 0.0, arm_3_joint: -1.5,
           arm_4_joint: 1.5, arm_5_joint: 0.0, arm_6_joint: 0.0, arm_7_joint: 0.0}
goal:                          # at the shelf: 2 m on, turned to face it, the arm raised
  joints: {base_x: 2.0, base_y: 0, base_yaw: "pi/2", arm_1_joint: 0.5, arm_2_joint: 0.4, arm_3_joint: -1.5,
           arm_4_joint: 1.0, arm_5_joint: 0.0, arm_6_joint: 0.0, arm_7_joint: 0.0}
