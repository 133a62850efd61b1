# The `lab` scene, laid out from seed 1.
scene: lab
scene_seed: 1
