# The `garage` scene, laid out from seed 1.
scene: garage
scene_seed: 1
