"""Benchmarks (``pywgsmoke bench NAME``): not tests. Each module has ``add_arguments(parser)``
and ``main(args) -> int`` and imports wgpu only when it runs, so ``pywgsmoke --help`` and the
argument parser load no GPU code."""
