//! The SwPC agent: conformal room sets (pure, IO-free), the vision-language scorer, descriptions
//! and instructions, the simulated user and the clarification dialogue, planning and driving,
//! episodes, experiments and their recorders.
