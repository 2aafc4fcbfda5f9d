pub(crate) mod flat;
