# Base of a chain campaign of planar3 (multibody/chain_presets.h):
#   armguard campaign --count 10000 --seed 1 --base cli/scenarios/planar3_campaign.yaml --out DIR
# Every run keeps this arm, its limits, the guard's margin and reserve and
# the plant; it draws its reference, period and payload (chain_campaign.h).
# The controller's model carries the arm's payload: for planar3's light
# distal links a model off by the interval would need a margin of more
# than a tenth of a joint's range (chain_mismatch_estimate.h).
chain: {preset: planar3}
guard:
  margin: 0.02
  payload: [0, 0.5]
  torque_reserve: 0.2
simulation:
  duration: 3
  plant: analytic
