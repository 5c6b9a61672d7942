//! The learning layer's tests, one binary (linked once): the hand-written gradients against
//! candle's autograd, the network written with candle-nn against the fast path, and the
//! learning options of SAC and A2C on the ISAC environment.
//! `cargo test -p uav-isac-rl` runs them alone.

mod candle_net;
mod gradients;
mod learning_options;
