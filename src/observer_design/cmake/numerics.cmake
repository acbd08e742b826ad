# Owned by the numerics part of observer_design: sources and tests of numerics.h.
set(OBSERVER_DESIGN_NUMERICS_SOURCES
)
set(OBSERVER_DESIGN_NUMERICS_TESTS
)
