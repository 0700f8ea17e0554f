//! `AddContactObstacle`: a touch felt on an approach joins the planner's obstacles as a contact
//! with the fixed covariance of eq. (13) (`GraspConfig::contact_sigma`).

use rosie_executive::{
    Category, Input, NodeError, NodeKind, Output, PortSpec, Status, SyncAction, TickCtx,
};

use crate::grasp::Contact;

use super::values::Touch;

/// Most contacts a mission keeps: each is an obstacle of every later plan, and a plan among
/// hundreds of them is a plan nobody can reason about. The oldest are dropped past it.
pub const MAX_CONTACTS: usize = 32;

pub(crate) fn kind() -> NodeKind {
    NodeKind::new(
        "AddContactObstacle",
        Category::Action,
        "Appends the touch's point to the contacts the grasp planner avoids (keeps the newest 32).",
    )
    .port(PortSpec::input::<Touch>(
        "touch",
        "Where the finger touched",
    ))
    .port(PortSpec::inout::<Vec<Contact>>(
        "contacts",
        "The contacts so far (initialise to [])",
    ))
    .sync_action(|cfg| {
        let out = cfg.output("contacts")?;
        Ok(AddContact {
            touch: cfg.input("touch")?,
            contacts_in: cfg.input("contacts")?,
            contacts_out: out,
        })
    })
}

struct AddContact {
    touch: Input<Touch>,
    contacts_in: Input<Vec<Contact>>,
    contacts_out: Output<Vec<Contact>>,
}

impl SyncAction for AddContact {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Result<Status, NodeError> {
        let touch = ctx.get(&self.touch)?;
        let mut contacts = ctx.get(&self.contacts_in)?;
        contacts.push(touch.contact());
        if contacts.len() > MAX_CONTACTS {
            contacts.drain(..contacts.len() - MAX_CONTACTS);
        }
        tracing::info!(
            "AddContactObstacle: contact at ({:.3}, {:.3}, {:.3}) m, {} in all",
            touch.point.x,
            touch.point.y,
            touch.point.z,
            contacts.len()
        );
        ctx.set(&self.contacts_out, contacts);
        Ok(Status::Success)
    }
}
