//! stub
use super::Context;
use harness::Result;
pub fn run(_cx: &mut Context) -> Result<()> {
    Ok(())
}
