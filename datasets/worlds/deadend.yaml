# The `deadend` scene, laid out from seed 1.
scene: deadend
scene_seed: 1
