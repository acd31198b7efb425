# The PUMA 560 (chain preset, multibody/chain_presets.h) on six axes (A-F)
# of one Galil controller: joints 1-3 driven by sinusoids past both of
# their limits, the wrist inside its own. Against the emulator:
#   armguard-galil-sim --scenario cli/scenarios/puma560_hardware.yaml --port 15023 &
#   armguard hardware cli/scenarios/puma560_hardware.yaml --out out/puma560_hw
# The guard's margin and torque reserve leave room for what the 1 kHz loop
# adds to the tracking error (a cycle of delay, held torque, encoder
# counts); its work bound (600 torque enclosures a sample) keeps the
# worst sample within the 10 ms period (docs/method.md section 8, "The work
# bound and the period"). The axes' torque constants give 10 % more than
# each joint's torque limit at 9.998 V (drivers::GalilAxesForTorques).
chain:
  preset: puma560
  payload: 1.0
reference:
  type: sinusoid
  offset: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  amplitude: [3.4, 2.6, 3.0, 1.0, 0.8, 1.0]
  frequency: [0.08, 0.1, 0.09, 0.2, 0.25, 0.2]
  phase: [0.0, 0.3, -0.2, 0.0, 0.5, 1.0]
guard:
  period: 0.01
  margin: 0.05
  payload: [0.5, 1.5]
  torque_reserve: 0.2
  max_enclosures: 600
simulation:
  duration: 10
  plant: simbody
hardware:
  address: "127.0.0.1:15023"
  axes:
    - {axis: A, torque_constant: 22.01}
    - {axis: B, torque_constant: 41.81}
    - {axis: C, torque_constant: 19.81}
    - {axis: D, torque_constant: 5.51}
    - {axis: E, torque_constant: 4.41}
    - {axis: F, torque_constant: 4.41}
  stop: {time_constant: 0.1, speed: 0.01, timeout: 2}
