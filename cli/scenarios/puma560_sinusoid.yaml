# The PUMA 560 (chain preset, multibody/chain_presets.h) with joints 1-3
# driven by sinusoids past both of their limits and the wrist joints
# inside theirs; the N-joint guard stops each joint short of its limits.
# Run: armguard simulate cli/scenarios/puma560_sinusoid.yaml --out out/puma560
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
  margin: 0.02
  payload: [0.5, 1.5]
  torque_reserve: 0.2
simulation:
  duration: 10
  plant: simbody
