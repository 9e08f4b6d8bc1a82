//! A tiny owned XML tree read with quick-xml: easier to validate than a streaming state machine.

use std::collections::BTreeMap;
use std::path::Path;

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use crate::error::{invalid, SspError};

fn attrs(path: &Path, e: &BytesStart) -> Result<BTreeMap<String, String>, SspError> {
    let mut map = BTreeMap::new();
    for a in e.attributes() {
        let a = a.map_err(|err| SspError::Xml { path: path.to_owned(), pos: 0, msg: err.to_string() })?;
        let key = String::from_utf8_lossy(a.key.local_name().as_ref()).into_owned();
        let val = a
            .unescape_value()
            .map_err(|err| SspError::Xml { path: path.to_owned(), pos: 0, msg: err.to_string() })?
            .into_owned();
        map.insert(key, val);
    }
    Ok(map)
}

/// A tiny owned XML tree: easier to validate than a streaming state machine.
#[derive(Debug, Clone)]
pub(crate) struct Node {
    pub(crate) name: String,
    pub(crate) attrs: BTreeMap<String, String>,
    pub(crate) children: Vec<Node>,
}

impl Node {
    pub(crate) fn child(&self, name: &str) -> Option<&Node> {
        self.children.iter().find(|c| c.name == name)
    }
    pub(crate) fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Node> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }
    pub(crate) fn attr(&self, name: &str) -> Option<&str> {
        self.attrs.get(name).map(|s| s.as_str())
    }
}

/// A finished element goes to its parent, or becomes the root (there is only one).
fn attach(path: &Path, stack: &mut [Node], root: &mut Option<Node>, node: Node) -> Result<(), SspError> {
    match stack.last_mut() {
        Some(parent) => parent.children.push(node),
        None if root.is_some() => return Err(invalid(path, "more than one root element")),
        None => *root = Some(node),
    }
    Ok(())
}

pub(crate) fn parse_tree(path: &Path, text: &str) -> Result<Node, SspError> {
    let mut reader = Reader::from_str(text);
    let mut stack: Vec<Node> = Vec::new();
    let mut root: Option<Node> = None;
    loop {
        let pos = reader.buffer_position();
        let ev = reader.read_event().map_err(|e| SspError::Xml { path: path.to_owned(), pos, msg: e.to_string() })?;
        match ev {
            Event::Start(e) => {
                let name = String::from_utf8_lossy(e.local_name().as_ref()).into_owned();
                stack.push(Node { name, attrs: attrs(path, &e)?, children: Vec::new() });
            }
            Event::Empty(e) => {
                let name = String::from_utf8_lossy(e.local_name().as_ref()).into_owned();
                let node = Node { name, attrs: attrs(path, &e)?, children: Vec::new() };
                attach(path, &mut stack, &mut root, node)?;
            }
            Event::End(_) => {
                let node = stack.pop().ok_or_else(|| SspError::Xml {
                    path: path.to_owned(),
                    pos,
                    msg: "unexpected closing tag".into(),
                })?;
                attach(path, &mut stack, &mut root, node)?;
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if !stack.is_empty() {
        return Err(SspError::Xml {
            path: path.to_owned(),
            pos: text.len() as u64,
            msg: format!("unexpected end of file inside <{}>", stack.last().unwrap().name),
        });
    }
    root.ok_or_else(|| invalid(path, "empty document"))
}
