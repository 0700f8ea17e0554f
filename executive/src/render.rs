//! `rosie show`: a built tree as indented text, Graphviz dot, or a mermaid flowchart.

use crate::tree_info::{NodeId, TreeInfo};
use std::fmt::Write;

/// Output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Indented text.
    Text,
    /// Graphviz dot.
    Dot,
    /// Mermaid flowchart.
    Mermaid,
}

/// Renders the whole tree.
pub fn render(info: &TreeInfo, format: Format) -> String {
    let mut out = String::new();
    if info.is_empty() {
        return out;
    }
    match format {
        Format::Text => text(info, NodeId(0), 0, &mut out),
        Format::Dot => {
            let _ = writeln!(out, "digraph \"{}\" {{", escape(info.name()));
            let _ = writeln!(out, "  node [fontname=\"Helvetica\"];");
            for n in info.nodes() {
                let shape = match n.category {
                    crate::Category::Action => "box",
                    crate::Category::Condition => "ellipse",
                    crate::Category::Control => "box, style=rounded",
                    crate::Category::Decorator => "diamond",
                    crate::Category::SubTree => "box, style=bold",
                };
                let mut label = n.label();
                if !n.ports().is_empty() {
                    label.push_str("\\n");
                    label.push_str(&escape(n.ports()));
                }
                let _ = writeln!(
                    out,
                    "  n{} [label=\"{}\", shape={shape}];",
                    n.id.index(),
                    escape_keep_newline(&label)
                );
                if let Some(p) = n.parent {
                    let _ = writeln!(out, "  n{} -> n{};", p.index(), n.id.index());
                }
            }
            out.push_str("}\n");
        }
        Format::Mermaid => {
            out.push_str("flowchart TD\n");
            for n in info.nodes() {
                let mut label = n.label().replace('"', "'");
                if !n.ports().is_empty() {
                    label.push_str("<br/>");
                    label.push_str(&n.ports().replace('"', "'"));
                }
                let _ = writeln!(out, "  n{}[\"{}\"]", n.id.index(), label);
                if let Some(p) = n.parent {
                    let _ = writeln!(out, "  n{} --> n{}", p.index(), n.id.index());
                }
            }
        }
    }
    out
}

fn text(info: &TreeInfo, id: NodeId, depth: usize, out: &mut String) {
    let n = info.node(id);
    let _ = write!(out, "{:indent$}{}", "", n.label(), indent = depth * 2);
    if !n.ports().is_empty() {
        let _ = write!(out, "  [{}]", n.ports());
    }
    if n.double {
        out.push_str("  (double)");
    }
    out.push('\n');
    for c in info.children(id) {
        text(info, c, depth + 1, out);
    }
}

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

fn escape_keep_newline(s: &str) -> String {
    s.replace('"', "\\\"")
}
