//! Dormand–Prince 8(5,3) (to come).
