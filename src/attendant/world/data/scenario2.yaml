# Paper Sec. IV-B, scenario 2: the target sits on a chair; another person stands near it.
name: scenario2
description: The target walks along the corridor and sits on a chair; another person stands beside the chair.
map: corridor.yaml
duration_s: 30
seats:
  - {id: chair1, kind: chair, pose: {x_m: 9.0, y_m: 4.05, yaw_deg: -90}}
robot:
  start: {x_m: 1.2, y_m: 2.0, yaw_deg: 0}
target:
  id: target
  start: {x_m: 2.2, y_m: 2.0, yaw_deg: 0}
  script:
    - walk: {to: [[6.5, 2.1], [8.6, 2.9]]}
    - sit: {seat: chair1}
others:
  - id: bystander
    start: {x_m: 8.0, y_m: 3.55, yaw_deg: 0}
    script:
      - stand: {}
