//! ssdo-codegen
