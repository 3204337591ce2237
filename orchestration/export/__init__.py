"""The whole walker as standard FMI artefacts: the body FMU (pythonfmu), the SSP of controller + body, and one
container FMU holding both (docs/fmu_walker.md)."""
