# resolved dexlift scenario of results.csv
material: 4
material_file: ''
strip_length_m: 0.0
gripper: G2
tcp: auto
working_arm: right
placement:
  x_m: 0.5
  y_m: -0.3
  yaw_deg: -90.0
planning:
  step_m: 0.001
  max_tcp_speed_m_per_s: 0.05
  duration_s: 0.0
  num_control_points: 24
  min_distance_m: 0.003
  position_tolerance_m: 0.001
  orientation_tolerance_deg: 0.5
simulation:
  num_links: 20
  pressure_kpa: 150.0
  sensor_rate_hz: 50.0
  grasp_s: 1.0
  hold_s: 2.0
  compensate_payload: true
  placement_noise_m: 0.001
  placement_noise_yaw_deg: 0.5
random_seed: 0
plant_config:
  time_step: 0.002
  use_sampled_output_ports: true
  penetration_allowance: 0.001
  stiction_tolerance: 0.0001
  contact_model: point
  discrete_contact_approximation: lagged
  sap_near_rigid_threshold: 1.0
  contact_surface_representation: polygon
  adjacent_bodies_collision_filters: true
directives: ['package://dexlift/cell/cell.dmd.yaml']
air_constants: {}
edge_offset_m: 0.005
bending_rigidity_scale: 1.0
