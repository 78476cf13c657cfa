//! Scratch that a clone does not copy: buffers whose contents never outlive one
//! operation (a step, a Jacobian refresh), kept between operations so that their
//! allocation is made once. A clone of their owner (a saved FMU state, a trial copy) starts
//! without them and allocates them at its first use.

/// A lazily allocated scratch value; `Clone` gives an empty one.
#[derive(Debug)]
pub struct Scratch<T>(pub Option<Box<T>>);

impl<T> Default for Scratch<T> {
    fn default() -> Self {
        Self(None)
    }
}

impl<T> Clone for Scratch<T> {
    fn clone(&self) -> Self {
        Self(None)
    }
}
