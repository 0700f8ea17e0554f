//! Ports: the typed, declared inputs and outputs of a node kind, and the handles a node uses to
//! read and write them.
//!
//! A node kind declares each port once (name, direction, Rust type, default, description). In
//! YAML a port takes a literal (any YAML value, converted to the port's type when the tree is
//! loaded) or a `{key}` blackboard reference. The builder resolves each port to a [`Binding`]
//! before the node exists, so a tick never parses, hashes or looks anything up.

use crate::blackboard::SlotId;
use crate::error::BuildError;
use crate::expr::Expr;
use crate::resources::Resources;
use crate::value::{PortValue, TypeInfo, Value};
use rosie_time::Clock;
use rosie_yaml::YamlValue;
use std::marker::PhantomData;
use std::sync::Arc;

/// Data flow of a port.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// Read by the node.
    In,
    /// Written by the node.
    Out,
    /// Read and written.
    InOut,
}

impl Direction {
    /// Does the node read it?
    pub fn reads(self) -> bool {
        matches!(self, Direction::In | Direction::InOut)
    }
    /// Does the node write it?
    pub fn writes(self) -> bool {
        matches!(self, Direction::Out | Direction::InOut)
    }
    /// `in`, `out`, `inout`.
    pub fn as_str(self) -> &'static str {
        match self {
            Direction::In => "in",
            Direction::Out => "out",
            Direction::InOut => "inout",
        }
    }
}

/// What a port's text means.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PortKind {
    /// A value (literal or `{key}`).
    Value,
    /// A boolean expression over blackboard keys (`battery > 0.2 && mode == 'pick'`); always a
    /// literal string.
    Expression,
    /// A value whose type is the type of another port of the same node (SetBlackboard's `value`
    /// follows `output_key`).
    SameTypeAs(&'static str),
}

/// The declaration of one port.
#[derive(Clone, Debug)]
pub struct PortSpec {
    /// Name, as written in YAML.
    pub name: &'static str,
    /// Direction.
    pub direction: Direction,
    /// Type.
    pub ty: TypeInfo,
    /// Default literal, used when the port is not written.
    pub default: Option<serde_json::Value>,
    /// The default as a literal, converted once.
    pub(crate) default_literal: Option<YamlValue>,
    /// Must the tree give it (an input without a default)?
    pub required: bool,
    /// Must it be a literal (it configures the node at build time)?
    pub literal_only: bool,
    /// Value, expression, or typed like another port.
    pub kind: PortKind,
    /// One line for `rosie schema` and `rosie show`.
    pub description: &'static str,
}

impl PortSpec {
    fn new(
        name: &'static str,
        direction: Direction,
        ty: TypeInfo,
        description: &'static str,
    ) -> Self {
        PortSpec {
            name,
            direction,
            ty,
            default: None,
            default_literal: None,
            required: direction == Direction::In || direction == Direction::InOut,
            literal_only: false,
            kind: PortKind::Value,
            description,
        }
    }

    /// An input of type `T`, required unless given a default.
    pub fn input<T: PortValue>(name: &'static str, description: &'static str) -> Self {
        Self::new(name, Direction::In, TypeInfo::of::<T>(), description)
    }

    /// An output of type `T`, optional (an unconnected output is not written).
    pub fn output<T: PortValue>(name: &'static str, description: &'static str) -> Self {
        let mut p = Self::new(name, Direction::Out, TypeInfo::of::<T>(), description);
        p.required = false;
        p
    }

    /// An input-output of type `T`.
    pub fn inout<T: PortValue>(name: &'static str, description: &'static str) -> Self {
        Self::new(name, Direction::InOut, TypeInfo::of::<T>(), description)
    }

    /// A port of any type.
    pub fn any(name: &'static str, direction: Direction, description: &'static str) -> Self {
        let mut p = Self::new(name, direction, TypeInfo::any(), description);
        p.required = direction.reads();
        p
    }

    /// An expression input (a literal string parsed when the tree loads).
    pub fn expression(name: &'static str, description: &'static str) -> Self {
        let mut p = Self::new(name, Direction::In, TypeInfo::of::<String>(), description);
        p.kind = PortKind::Expression;
        p.literal_only = true;
        p
    }

    /// Gives a default (and so makes the port optional).
    pub fn default(mut self, v: serde_json::Value) -> Self {
        self.default_literal = Some(YamlValue::from_json(&v));
        self.default = Some(v);
        self.required = false;
        self
    }

    /// Makes the port optional without a default.
    pub fn optional(mut self) -> Self {
        self.required = false;
        self
    }

    /// Makes the port required (an output that must be connected).
    pub fn required(mut self) -> Self {
        self.required = true;
        self
    }

    /// Requires a literal.
    pub fn literal_only(mut self) -> Self {
        self.literal_only = true;
        self
    }

    /// Types this port like another port of the node.
    pub fn same_type_as(mut self, other: &'static str) -> Self {
        self.kind = PortKind::SameTypeAs(other);
        self
    }
}

/// What a port is connected to, once the tree is built.
#[derive(Debug, Clone)]
pub enum Binding {
    /// A literal, already converted to the port's type.
    Literal(Box<dyn Value>),
    /// A blackboard slot.
    Slot(SlotId),
    /// Nothing (an optional port left out).
    Unset,
    /// Moved into the node's input handle while building.
    Taken,
}

/// A typed input handle, kept by the node and read with [`crate::TickCtx::get`].
#[derive(Debug, Clone)]
pub struct Input<T> {
    pub(crate) name: &'static str,
    pub(crate) binding: Binding,
    _t: PhantomData<fn() -> T>,
}

impl<T: PortValue> Input<T> {
    /// Is it connected to a literal or a key?
    pub fn is_set(&self) -> bool {
        !matches!(self.binding, Binding::Unset)
    }
    /// The literal, when the port was given one.
    pub fn literal(&self) -> Option<&T> {
        match &self.binding {
            Binding::Literal(v) => v.as_any().downcast_ref::<T>(),
            _ => None,
        }
    }
}

/// A typed output handle, written with [`crate::TickCtx::set`]. Copyable, so an async action's
/// future can carry it.
#[derive(Debug)]
pub struct Output<T> {
    pub(crate) slot: Option<SlotId>,
    _t: PhantomData<fn() -> T>,
}

impl<T> Clone for Output<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Output<T> {}

impl<T> Output<T> {
    /// Is it connected to a key?
    pub fn is_connected(&self) -> bool {
        self.slot.is_some()
    }
}

/// An untyped input handle.
#[derive(Debug, Clone)]
pub struct AnyInput {
    pub(crate) name: &'static str,
    pub(crate) binding: Binding,
}

/// An untyped output handle.
#[derive(Debug, Clone, Copy)]
pub struct AnyOutput {
    pub(crate) slot: Option<SlotId>,
}

/// What a node factory gets: the node's resolved ports, the tree's clock and the build's
/// resources.
pub struct NodeConfig<'a> {
    pub(crate) specs: &'a [PortSpec],
    pub(crate) children: usize,
    pub(crate) bindings: &'a mut [Binding],
    pub(crate) expressions: Vec<(usize, Expr)>,
    pub(crate) clock: &'a Arc<dyn Clock>,
    pub(crate) resources: &'a Resources,
}

impl<'a> NodeConfig<'a> {
    fn index(&self, name: &str) -> Result<usize, BuildError> {
        self.specs
            .iter()
            .position(|p| p.name == name)
            .ok_or_else(|| BuildError::UndeclaredPort(name.to_string()))
    }

    fn typed(&self, name: &str, requested: &TypeInfo) -> Result<usize, BuildError> {
        let i = self.index(name)?;
        let spec = &self.specs[i];
        if spec.ty.id.is_some() && !spec.ty.same(requested) {
            return Err(BuildError::PortType {
                port: name.to_string(),
                declared: spec.ty.name,
                requested: requested.name,
            });
        }
        Ok(i)
    }

    /// Moves a binding out (a literal is not copied); a port gives one input handle.
    fn take(&mut self, i: usize) -> Result<Binding, BuildError> {
        match std::mem::replace(&mut self.bindings[i], Binding::Taken) {
            Binding::Taken => Err(BuildError::Invalid(format!(
                "the input handle of port `{}` was asked for twice",
                self.specs[i].name
            ))),
            b => Ok(b),
        }
    }

    /// The input handle of port `name`.
    pub fn input<T: PortValue>(&mut self, name: &'static str) -> Result<Input<T>, BuildError> {
        let i = self.typed(name, &TypeInfo::of::<T>())?;
        if !self.specs[i].direction.reads() {
            return Err(BuildError::Direction(name.into()));
        }
        Ok(Input {
            name: self.specs[i].name,
            binding: self.take(i)?,
            _t: PhantomData,
        })
    }

    /// The output handle of port `name`.
    pub fn output<T: PortValue>(&mut self, name: &'static str) -> Result<Output<T>, BuildError> {
        let i = self.typed(name, &TypeInfo::of::<T>())?;
        if !self.specs[i].direction.writes() {
            return Err(BuildError::Direction(name.into()));
        }
        let slot = match &self.bindings[i] {
            Binding::Slot(s) => Some(*s),
            _ => None,
        };
        Ok(Output {
            slot,
            _t: PhantomData,
        })
    }

    /// The untyped input handle of port `name`.
    pub fn input_any(&mut self, name: &'static str) -> Result<AnyInput, BuildError> {
        let i = self.index(name)?;
        Ok(AnyInput {
            name: self.specs[i].name,
            binding: self.take(i)?,
        })
    }

    /// The untyped output handle of port `name`.
    pub fn output_any(&mut self, name: &'static str) -> Result<AnyOutput, BuildError> {
        let i = self.index(name)?;
        let slot = match &self.bindings[i] {
            Binding::Slot(s) => Some(*s),
            _ => None,
        };
        Ok(AnyOutput { slot })
    }

    /// A literal-only port's value (its default when left out, `None` when optional and unset).
    pub fn literal<T: PortValue>(&mut self, name: &'static str) -> Result<Option<T>, BuildError> {
        let i = self.typed(name, &TypeInfo::of::<T>())?;
        match &self.bindings[i] {
            Binding::Literal(v) => Ok(v.as_any().downcast_ref::<T>().cloned()),
            Binding::Unset | Binding::Taken => Ok(None),
            Binding::Slot(_) => Err(BuildError::NeedsLiteral(name.into())),
        }
    }

    /// The parsed expression of an expression port.
    pub fn expression(&mut self, name: &'static str) -> Result<Option<Expr>, BuildError> {
        let i = self.index(name)?;
        Ok(self
            .expressions
            .iter()
            .position(|(j, _)| *j == i)
            .map(|k| self.expressions.swap_remove(k).1))
    }

    /// Number of children the node has.
    pub fn children(&self) -> usize {
        self.children
    }

    /// The tree's clock.
    pub fn clock(&self) -> Arc<dyn Clock> {
        self.clock.clone()
    }

    /// The build's resource of type `T` (the robot a skill drives), or an error naming the type
    /// when the build was not given one: the tree then fails to load, at this node.
    pub fn resource<T: std::any::Any + Send + Sync>(&self) -> Result<Arc<T>, BuildError> {
        self.resources
            .get::<T>()
            .ok_or(BuildError::MissingResource(std::any::type_name::<T>()))
    }
}
