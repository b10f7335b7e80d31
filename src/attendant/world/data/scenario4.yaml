# Paper Sec. IV-B, scenario 4: the target sits on a bench; another person stands near it.
name: scenario4
description: The target walks along the corridor and sits on a bench; another person stands beside the bench.
map: corridor.yaml
duration_s: 30
seats:
  - {id: bench1, kind: bench, pose: {x_m: 10.5, y_m: 0.95, yaw_deg: 90}, width_m: 1.5}
robot:
  start: {x_m: 1.2, y_m: 2.6, yaw_deg: 0}
target:
  id: target
  start: {x_m: 2.2, y_m: 2.6, yaw_deg: 0}
  script:
    - walk: {to: [[7.0, 2.5], [10.2, 1.9]]}
    - sit: {seat: bench1, offset_across_m: 0.3}
others:
  - id: bystander
    start: {x_m: 9.0, y_m: 1.45, yaw_deg: 0}
    script:
      - stand: {}
