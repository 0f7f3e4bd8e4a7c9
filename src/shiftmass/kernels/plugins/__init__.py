"""Engine plugins (see ``kernels/closed_loop.py`` for the interface): plants, controllers, mass drivers."""
