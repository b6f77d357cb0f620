//! The static wiring matrix H of `StateSpace::close` (inputs = H · outputs), filled block by block.

use nalgebra::DMatrix;

pub struct Wiring {
    pub h: DMatrix<f64>,
}

impl Wiring {
    pub fn new(n_inputs: usize, n_outputs: usize) -> Wiring {
        Wiring {
            h: DMatrix::zeros(n_inputs, n_outputs),
        }
    }

    /// Inputs `input..input+len` += `gain` × outputs `output..output+len`, channel by channel.
    pub fn connect(mut self, input: usize, output: usize, len: usize, gain: f64) -> Wiring {
        for i in 0..len {
            self.h[(input + i, output + i)] += gain;
        }
        self
    }
}
