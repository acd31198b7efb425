# Base of a chain campaign of the PUMA 560 (multibody/chain_presets.h):
#   armguard campaign --count 10000 --seed 1 --base cli/scenarios/puma560_campaign.yaml --out DIR
# Every run keeps this arm, its limits, the guard's reserve and the plant;
# it draws its reference, period, the arm's payload and the controller
# model's, and widens the margin (0.02 rad at least) for the mismatch
# (chain_campaign.h).
chain: {preset: puma560}
guard:
  margin: 0.02
  payload: [0.5, 1.5]
  torque_reserve: 0.2
simulation:
  duration: 3
  plant: analytic
