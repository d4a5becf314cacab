# The shared game state (issue: Shared game state over Cyclone DDS).
