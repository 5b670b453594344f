"""The learners a user would pick instead of an EN, in robot time: deep RL (``skrl``, JAX on the CPU).

They see what the EN senses, as plain numbers (``observation``), and never import the EN core, nor
the core them (import-linter contracts in ``pyproject.toml``). ``expnet.studies.peers`` runs them
through the studies' protocols.
"""
