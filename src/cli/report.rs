//! The demo's report as one list of blocks, written twice: `report.md` (figures linked beside it) and a
//! self-contained `report.html` (figures embedded as base64 PNG), so the same text and numbers are in both.

use anyhow::{Context, Result};
use base64::Engine;
use std::path::Path;

pub enum Block {
    Heading(u8, String),
    Paragraph(String),
    /// Header row, then rows.
    Table(Vec<String>, Vec<Vec<String>>),
    /// File name (in the report's directory) and caption.
    Figure(String, String),
    /// Lines shown as code (commands).
    Code(Vec<String>),
}

#[derive(Default)]
pub struct Report {
    pub blocks: Vec<Block>,
}

impl Report {
    pub fn h(&mut self, level: u8, text: impl Into<String>) {
        self.blocks.push(Block::Heading(level, text.into()));
    }
    pub fn p(&mut self, text: impl Into<String>) {
        self.blocks.push(Block::Paragraph(text.into()));
    }
    pub fn table(&mut self, header: &[&str], rows: Vec<Vec<String>>) {
        self.blocks
            .push(Block::Table(header.iter().map(|s| s.to_string()).collect(), rows));
    }
    pub fn figure(&mut self, file: impl Into<String>, caption: impl Into<String>) {
        self.blocks.push(Block::Figure(file.into(), caption.into()));
    }
    pub fn code(&mut self, lines: &[String]) {
        self.blocks.push(Block::Code(lines.to_vec()));
    }

    /// The figures the report names (file names in its directory).
    pub fn figures(&self) -> Vec<String> {
        self.blocks
            .iter()
            .filter_map(|b| match b {
                Block::Figure(f, _) => Some(f.clone()),
                _ => None,
            })
            .collect()
    }

    pub fn markdown(&self) -> String {
        let mut s = String::new();
        for b in &self.blocks {
            match b {
                Block::Heading(l, t) => s += &format!("{} {t}\n\n", "#".repeat(*l as usize)),
                Block::Paragraph(t) => s += &format!("{t}\n\n"),
                Block::Table(h, rows) => {
                    s += &format!("| {} |\n|{}\n", h.join(" | "), "---|".repeat(h.len()));
                    for r in rows {
                        s += &format!("| {} |\n", r.join(" | "));
                    }
                    s += "\n";
                }
                Block::Figure(f, c) => s += &format!("![{c}]({f})\n\n*{c}*\n\n"),
                Block::Code(lines) => s += &format!("```\n{}\n```\n\n", lines.join("\n")),
            }
        }
        s
    }

    /// HTML with every figure read from `dir` and embedded.
    pub fn html(&self, dir: &Path, title: &str) -> Result<String> {
        let esc = |t: &str| t.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
        // `code` spans, **bold** and *italics* of the markdown text, the only inline markup the report uses
        let inline = |t: &str| {
            let mut out = String::new();
            for (k, part) in esc(t).split('`').enumerate() {
                if k % 2 == 1 {
                    out += &format!("<code>{part}</code>");
                } else {
                    for (b, piece) in part.split("**").enumerate() {
                        if b % 2 == 1 {
                            out += &format!("<b>{piece}</b>");
                        } else if piece.matches('*').count() % 2 == 0 {
                            // *italics* (a title), only where the stars pair up
                            for (i, t) in piece.split('*').enumerate() {
                                if i % 2 == 1 {
                                    out += &format!("<i>{t}</i>");
                                } else {
                                    out += t;
                                }
                            }
                        } else {
                            out += piece;
                        }
                    }
                }
            }
            out
        };
        let mut s = format!(
            "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{}</title>\n<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.4}}table{{border-collapse:collapse}}td,th{{border:1px solid #aaa;padding:2px 8px;text-align:right}}img{{max-width:100%}}figcaption{{font-style:italic}}pre{{background:#f4f4f4;padding:0.5em}}</style></head><body>\n",
            esc(title)
        );
        for b in &self.blocks {
            match b {
                Block::Heading(l, t) => s += &format!("<h{l}>{}</h{l}>\n", inline(t)),
                Block::Paragraph(t) => s += &format!("<p>{}</p>\n", inline(t)),
                Block::Table(h, rows) => {
                    s += "<table><tr>";
                    for c in h {
                        s += &format!("<th>{}</th>", inline(c));
                    }
                    s += "</tr>\n";
                    for r in rows {
                        s += "<tr>";
                        for c in r {
                            s += &format!("<td>{}</td>", inline(c));
                        }
                        s += "</tr>\n";
                    }
                    s += "</table>\n";
                }
                Block::Figure(f, c) => {
                    let path = dir.join(f);
                    let bytes =
                        std::fs::read(&path).with_context(|| format!("reading {} for report.html", path.display()))?;
                    let b64 = base64::engine::general_purpose::STANDARD.encode(bytes);
                    s += &format!(
                        "<figure><img alt=\"{}\" src=\"data:image/png;base64,{b64}\"><figcaption>{}</figcaption></figure>\n",
                        esc(c),
                        inline(c)
                    );
                }
                Block::Code(lines) => s += &format!("<pre>{}</pre>\n", esc(&lines.join("\n"))),
            }
        }
        s += "</body></html>\n";
        Ok(s)
    }
}
