//! The layered search trees of the witness searches ([`super::swing_up`], [`super::beam`]):
//! one layer of kept states per step, each remembering the state of the step before it came
//! from and the choice (torque, action) that brought it.

/// A kept state, where it came from, and by which choice.
#[derive(Clone, Copy, Debug)]
pub struct Node<S, A> {
    pub state: S,
    /// Its parent's index in the layer before.
    pub parent: u32,
    pub choice: A,
}

/// The choices from the root (layer 0) to node `k` of layer `t`, in order.
pub fn path<S, A: Copy>(layers: &[Vec<Node<S, A>>], t: usize, k: usize) -> Vec<A> {
    let mut choices = Vec::with_capacity(t);
    let (mut step, mut idx) = (t, k);
    while step > 0 {
        let node = &layers[step][idx];
        choices.push(node.choice);
        idx = node.parent as usize;
        step -= 1;
    }
    choices.reverse();
    choices
}
