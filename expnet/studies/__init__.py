"""The paper's three studies (§3.3) and their controls, seeded, on the simulated Pioneer."""
