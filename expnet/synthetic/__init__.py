"""A numpy-only toy of the Pioneer's view, and the demo that grows an EN in it (``expnet demo``)."""
