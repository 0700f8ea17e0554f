//! Reading a skill's optional inputs.

use rosie_executive::{BlackboardError, Input, NodeError, PortValue, TickCtx};

/// An optional input's value: `None` when the port is not connected, or when its key has no
/// value yet (the first `ClearView` of a mission, before anything was seen).
pub(crate) fn optional<T: PortValue>(
    ctx: &TickCtx<'_>,
    port: &Input<T>,
) -> Result<Option<T>, NodeError> {
    if !port.is_set() {
        return Ok(None);
    }
    match ctx.get(port) {
        Ok(v) => Ok(Some(v)),
        Err(NodeError::Input {
            source: BlackboardError::Empty { .. },
            ..
        }) => Ok(None),
        Err(e) => Err(e),
    }
}
