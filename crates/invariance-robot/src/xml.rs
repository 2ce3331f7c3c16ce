//! The XML layer of the readers: a document parsed by `roxmltree` (read-only, no DTD,
//! no entity expansion) within the [`LoadLimits`], copied into a small owned tree of
//! elements with their line numbers, so that every error names the element and where
//! it is, and MJCF `<include>` can splice another file's elements in place.
//!
//! Only elements and their attributes are kept; text, comments and processing
//! instructions are dropped (neither format puts data in text).

use crate::error::RobotError;
use crate::load::LoadLimits;

/// One XML element.
#[derive(Debug, Clone)]
pub(crate) struct Element {
    pub name: String,
    pub attributes: Vec<(String, String)>,
    pub children: Vec<Element>,
    /// 1-based line of the start tag.
    pub line: u32,
    /// The file it came from, for messages (empty for the top document).
    pub file: std::rc::Rc<str>,
}

impl Element {
    pub fn attribute(&self, name: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    pub fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }

    pub fn child(&self, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.name == name)
    }

    /// `link "base" (line 12)`, or `inertia (line 14)` for an element without a name;
    /// the file is added when it is not the top document.
    pub fn label(&self) -> String {
        let place = if self.file.is_empty() {
            format!("line {}", self.line)
        } else {
            format!("{}, line {}", self.file, self.line)
        };
        match self.attribute("name") {
            Some(name) => format!("{} {name:?} ({place})", self.name),
            None => format!("{} ({place})", self.name),
        }
    }

    /// The label of this element inside `owner`: `origin (line 14) of link "a"`.
    pub fn label_in(&self, owner: &str) -> String {
        format!("{} of {owner}", self.label())
    }
}

/// Parses `text` into an owned element tree, within `limits`; `file` names the source
/// in messages (empty for the document given by the caller).
pub(crate) fn parse(text: &str, file: &str, limits: &LoadLimits) -> Result<Element, RobotError> {
    check_size(text.len(), limits)?;
    let options = roxmltree::ParsingOptions {
        allow_dtd: false,
        nodes_limit: u32::try_from(limits.max_xml_nodes).unwrap_or(u32::MAX),
        ..roxmltree::ParsingOptions::default()
    };
    let doc = roxmltree::Document::parse_with_options(text, options).map_err(|e| match e {
        roxmltree::Error::NodesLimitReached => RobotError::LimitExceeded {
            what: "XML nodes",
            limit: limits.max_xml_nodes,
        },
        other => RobotError::Parse(if file.is_empty() {
            other.to_string()
        } else {
            format!("{file}: {other}")
        }),
    })?;
    let file: std::rc::Rc<str> = std::rc::Rc::from(file);
    // Depth first, without recursion: the depth is checked before an element is copied,
    // so a deep document is refused with an error instead of exhausting the stack.
    let root = doc.root_element();
    let mut lines = Lines {
        text,
        pos: 0,
        line: 1,
    };
    let mut stack: Vec<(roxmltree::Node<'_, '_>, Element)> =
        vec![(root, copy(&mut lines, root, &file))];
    let mut pending: Vec<roxmltree::Children<'_, '_>> = vec![root.children()];
    while let Some(children) = pending.last_mut() {
        match children.next() {
            Some(node) if node.is_element() => {
                if stack.len() >= limits.max_depth {
                    return Err(RobotError::LimitExceeded {
                        what: "XML nesting depth",
                        limit: limits.max_depth,
                    });
                }
                stack.push((node, copy(&mut lines, node, &file)));
                pending.push(node.children());
            }
            Some(_) => {}
            None => {
                pending.pop();
                let Some((_, done)) = stack.pop() else {
                    break;
                };
                match stack.last_mut() {
                    Some((_, parent)) => parent.children.push(done),
                    None => return Ok(done),
                }
            }
        }
    }
    // The loop returns when the root is finished; an empty stack cannot be reached first.
    Err(RobotError::Parse("empty document".to_string()))
}

/// Refuses a file above the size limit.
pub(crate) fn check_size(bytes: usize, limits: &LoadLimits) -> Result<(), RobotError> {
    if bytes > limits.max_file_bytes {
        return Err(RobotError::LimitExceeded {
            what: "file size in bytes",
            limit: limits.max_file_bytes,
        });
    }
    Ok(())
}

/// Line numbers of increasing byte positions, counted from the last one asked for (the
/// walk visits elements in document order), so that numbering every element costs one
/// pass over the text rather than one per element.
struct Lines<'t> {
    text: &'t str,
    pos: usize,
    line: u32,
}

impl Lines<'_> {
    fn at(&mut self, pos: usize) -> u32 {
        if pos < self.pos {
            self.pos = 0;
            self.line = 1;
        }
        let end = pos.min(self.text.len());
        let newlines = self.text.as_bytes()[self.pos..end]
            .iter()
            .filter(|b| **b == b'\n')
            .count();
        self.line = self
            .line
            .saturating_add(u32::try_from(newlines).unwrap_or(u32::MAX));
        self.pos = end;
        self.line
    }
}

fn copy(lines: &mut Lines<'_>, node: roxmltree::Node<'_, '_>, file: &std::rc::Rc<str>) -> Element {
    let line = lines.at(node.range().start);
    Element {
        name: node.tag_name().name().to_string(),
        attributes: node
            .attributes()
            .map(|a| (a.name().to_string(), a.value().to_string()))
            .collect(),
        children: Vec::new(),
        line,
        file: file.clone(),
    }
}

/// Reads attribute values as numbers, naming the element in every error.
pub(crate) struct Attributes<'a> {
    pub element: &'a Element,
    pub label: String,
}

impl<'a> Attributes<'a> {
    pub fn new(element: &'a Element, label: String) -> Self {
        Attributes { element, label }
    }

    pub fn invalid(&self, attribute: &str, value: &str, reason: impl Into<String>) -> RobotError {
        RobotError::InvalidAttribute {
            element: self.label.clone(),
            attribute: attribute.to_string(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    pub fn text(&self, name: &str) -> Option<&'a str> {
        self.element.attribute(name)
    }

    pub fn required_text(&self, name: &str) -> Result<&'a str, RobotError> {
        self.text(name).ok_or_else(|| RobotError::MissingAttribute {
            element: self.label.clone(),
            attribute: name.to_string(),
        })
    }

    /// Whitespace-separated finite numbers; `None` when the attribute is absent.
    pub fn numbers(&self, name: &str) -> Result<Option<Vec<f64>>, RobotError> {
        let Some(text) = self.text(name) else {
            return Ok(None);
        };
        let mut values = Vec::new();
        for word in text.split_ascii_whitespace() {
            if values.len() >= 64 {
                return Err(self.invalid(name, text, "more than 64 numbers"));
            }
            let v: f64 = word
                .parse()
                .map_err(|_| self.invalid(name, text, format!("{word:?} is not a number")))?;
            if !v.is_finite() {
                return Err(self.invalid(name, text, "is not finite"));
            }
            values.push(v);
        }
        Ok(Some(values))
    }

    /// Exactly `N` finite numbers, or `None` when absent.
    pub fn array<const N: usize>(&self, name: &str) -> Result<Option<[f64; N]>, RobotError> {
        let Some(values) = self.numbers(name)? else {
            return Ok(None);
        };
        <[f64; N]>::try_from(values.as_slice())
            .map(Some)
            .map_err(|_| {
                self.invalid(
                    name,
                    self.text(name).unwrap_or_default(),
                    format!("needs {N} numbers, got {}", values.len()),
                )
            })
    }

    /// One finite number, or `None` when absent.
    pub fn number(&self, name: &str) -> Result<Option<f64>, RobotError> {
        Ok(self.array::<1>(name)?.map(|[v]| v))
    }

    /// A number that must be `>= 0` when present (0 when absent).
    pub fn nonnegative(&self, name: &str) -> Result<f64, RobotError> {
        let value = self.number(name)?.unwrap_or(0.0);
        if value < 0.0 {
            return Err(self.invalid(name, self.text(name).unwrap_or_default(), "must be >= 0"));
        }
        Ok(value)
    }

    /// Checks `|v| <= bound` for every entry of an attribute already read.
    pub fn bounded(
        &self,
        name: &str,
        values: &[f64],
        bound: f64,
        what: &str,
    ) -> Result<(), RobotError> {
        if values.iter().all(|v| v.abs() <= bound) {
            Ok(())
        } else {
            Err(self.invalid(
                name,
                self.text(name).unwrap_or_default(),
                format!("{what} above {bound:e} in magnitude is outside the physical range"),
            ))
        }
    }
}
