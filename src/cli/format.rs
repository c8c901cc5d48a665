//! Number and table formatting shared by every subcommand.
