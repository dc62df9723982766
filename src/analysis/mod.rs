//! Order-domain analysis of recorded or streamed signals (SPEC.md §6, §6a).
