"""Watching runs: Rerun recordings, composite video frames and MP4 clips (the ``viz`` extra).

Nothing outside ``viz`` and the CLI imports it; the core never does.
"""
