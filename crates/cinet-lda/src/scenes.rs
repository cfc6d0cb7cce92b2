//! Reading scenes from JSON Lines (`design.md`'s format). To be written.
