"""Code generators: symbolic derivations that write compiled modules of the runtime packages."""
