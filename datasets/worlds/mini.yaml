# The `mini` scene, laid out from seed 1.
scene: mini
scene_seed: 1
