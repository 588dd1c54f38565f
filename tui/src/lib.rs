//! Terminal views of mfde.
