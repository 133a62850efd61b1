# The `factory` scene, laid out from seed 1.
scene: factory
scene_seed: 1
