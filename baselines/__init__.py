"""Classical controllers for KneeExo-v0."""
