//! CityEngine CGA text for a grammar, and a parser for the subset written here.
//!
//! Written: a header comment for people, `// key: value` lines that carry what CGA has no
//! place for (the source's size and hash, the materials), `version` and `attr` lines, one rule
//! per symbol and a `PhotoTile` rule that textures a terminal with its part of the photo.
//! Sizes are metres with 4 decimals; `~` marks floating parts, `{ ... }*` repeats.
//! `split(y)` lists parts from the bottom up (CGA's y axis points up, the photo's rows down),
//! and texture coordinates have v up. Terminals: `t(0, 0, d)` for a recess, `extrude(d)` for a
//! ledge, `set(material.name, ...)` (and `material.ior` and `material.roughness` for glass,
//! `material.opacity` below 1), then `PhotoTile(u0, v0, u1, v1)`.

use std::fmt::Write as _;

use super::{Body, Grammar, GrammarSource, Item, Part, Rule, Sizing, SizingReason, Terminal};
use crate::{Axis, Material, MaterialId, MaterialKind, Rect};

/// A CGA text that is not in the subset [`write_cga`] writes.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct CgaError {
    pub line: usize,
    pub message: String,
}

fn num(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    };
    if s == "-0" { "0".into() } else { s }
}

/// Metres: 4 decimals (0.1 mm), in exponent form below 1 cm so no size becomes 0.
fn size(v: f64) -> String {
    if v != 0.0 && v.abs() < 0.01 {
        format!("{v:e}")
    } else {
        num(v, 4)
    }
}

/// Text for inside the `/** */` header: it must not end the comment.
fn in_comment(s: &str) -> String {
    s.replace("*/", "* /")
}

/// Writes `g` as CGA.
pub fn write_cga(g: &Grammar) -> String {
    let mut out = String::new();
    let src = &g.source;
    let (w, h) = (f64::from(src.width_px), f64::from(src.height_px));
    let _ = writeln!(out, "/**");
    let _ = writeln!(
        out,
        " * Facade rules for {}, extracted by facade {}.",
        in_comment(&src.document),
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(
        out,
        " * Photo {} ({} x {} px); facade {} m x {} m at {} m per pixel.",
        in_comment(&src.photo.display().to_string()),
        src.width_px,
        src.height_px,
        size(g.size_m[0]),
        size(g.size_m[1]),
        g.metres_per_px
    );
    let _ = writeln!(
        out,
        " * {} rules, {} repeats. Sizes are metres: \"~\" floats (stretches; inside {{ }}* it",
        g.rules.len(),
        g.repeats()
    );
    let _ = writeln!(
        out,
        " * repeats as often as fits), a size without \"~\" is fixed. split(y) lists parts from"
    );
    let _ = writeln!(
        out,
        " * the bottom up: CGA's y axis points up, the photo's rows go down."
    );
    let _ = writeln!(out, " */");
    let _ = writeln!(out, "// facade-rules: {}", g.format);
    let _ = writeln!(out, "// document: {}", quote(&src.document));
    let _ = writeln!(out, "// photo: {}", quote(&src.photo.to_string_lossy()));
    let _ = writeln!(out, "// photo-px: {} {}", src.width_px, src.height_px);
    let _ = writeln!(out, "// content-hash: {}", src.content_hash);
    let _ = writeln!(out, "// metres-per-px: {}", g.metres_per_px);
    let _ = writeln!(out, "// size-m: {} {}", g.size_m[0], g.size_m[1]);
    let _ = writeln!(out, "// min-shape-px: {}", g.min_shape_px);
    for m in &g.materials {
        let kind = match m.kind {
            MaterialKind::Plain => "plain".to_owned(),
            MaterialKind::Glass { ior, roughness } => format!("glass {ior} {roughness}"),
        };
        let _ = writeln!(out, "// material: {} {kind} {}", m.id.0, quote(&m.name));
    }
    let _ = writeln!(out);
    let _ = writeln!(out, "version \"2023.0\"");
    let _ = writeln!(out);
    let _ = writeln!(out, "attr photo = {}", quote(&src.photo.to_string_lossy()));
    for rule in &g.rules {
        let _ = writeln!(out);
        let _ = writeln!(out, "// shapes: {}", rule.instances);
        let _ = writeln!(out, "{} -->", rule.symbol);
        match &rule.body {
            Body::Split { axis, parts } => {
                let _ = writeln!(out, "    split({axis}) {{ {} }}", split_parts(*axis, parts));
                let fixed: Vec<String> = parts
                    .iter()
                    .flat_map(Part::items)
                    .filter(|i| i.sizing == Sizing::Fixed)
                    .map(|i| format!("{} ({})", i.symbol, i.reason.describe()))
                    .collect();
                if !fixed.is_empty() {
                    let _ = writeln!(out, "    // fixed: {}", fixed.join(", "));
                }
            }
            Body::Terminal(t) => {
                if t.depth_m < 0.0 {
                    let _ = writeln!(out, "    t(0, 0, {})", size(t.depth_m));
                } else if t.depth_m > 0.0 {
                    let _ = writeln!(out, "    extrude({})", size(t.depth_m));
                }
                let material = g.materials.iter().find(|m| m.id == t.material);
                if let Some(m) = material {
                    let _ = writeln!(out, "    set(material.name, {})", quote(&m.name));
                    if let MaterialKind::Glass { ior, roughness } = m.kind {
                        let _ = writeln!(out, "    set(material.ior, {ior})");
                        let _ = writeln!(out, "    set(material.roughness, {roughness})");
                    }
                }
                if t.opacity < 1.0 {
                    let _ = writeln!(out, "    set(material.opacity, {})", num(t.opacity, 6));
                }
                let r = t.texture_px;
                let _ = writeln!(
                    out,
                    "    PhotoTile({}, {}, {}, {})",
                    num(r.x0 / w, 6),
                    num(1.0 - r.y1 / h, 6),
                    num(r.x1 / w, 6),
                    num(1.0 - r.y0 / h, 6)
                );
            }
        }
    }
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "// The part (u0, v0)-(u1, v1) of the photo, v up, stretched over the shape's front."
    );
    let _ = writeln!(out, "PhotoTile(u0, v0, u1, v1) -->");
    let _ = writeln!(out, "    setupProjection(0, scope.xy, scope.sx, scope.sy)");
    let _ = writeln!(out, "    texture(photo)");
    let _ = writeln!(out, "    projectUV(0)");
    let _ = writeln!(out, "    scaleUV(0, u1 - u0, v1 - v0)");
    let _ = writeln!(out, "    translateUV(0, u0, v0)");
    out
}

fn quote(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into())
}

fn split_parts(axis: Axis, parts: &[Part]) -> String {
    let item = |i: &Item| {
        let mark = if i.sizing == Sizing::Floating {
            "~"
        } else {
            ""
        };
        format!("{mark}{} : {}", size(i.size_m), i.symbol)
    };
    // Bottom-up along y.
    let ordered: Vec<&Part> = match axis {
        Axis::X => parts.iter().collect(),
        Axis::Y => parts.iter().rev().collect(),
    };
    ordered
        .into_iter()
        .map(|p| match p {
            Part::One(i) => item(i),
            Part::Repeat(items) => {
                let mut items: Vec<&Item> = items.iter().collect();
                if axis == Axis::Y {
                    items.reverse();
                }
                let inner: Vec<String> = items.into_iter().map(item).collect();
                format!("{{ {} }}*", inner.join(" | "))
            }
        })
        .collect::<Vec<_>>()
        .join(" | ")
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    Num(f64),
    Str(String),
    Arrow,
    Punct(char),
    Comment(String),
}

fn tokenize(text: &str) -> Result<Vec<(Tok, usize)>, CgaError> {
    let mut out = Vec::new();
    let chars: Vec<char> = text.chars().collect();
    let (mut i, mut line) = (0, 1);
    let err = |line, message: String| CgaError { line, message };
    while i < chars.len() {
        let c = chars[i];
        if c == '\n' {
            line += 1;
            i += 1;
        } else if c.is_whitespace() {
            i += 1;
        } else if c == '/' && chars.get(i + 1) == Some(&'/') {
            let start = i + 2;
            while i < chars.len() && chars[i] != '\n' {
                i += 1;
            }
            let body: String = chars[start..i].iter().collect();
            out.push((Tok::Comment(body.trim().to_owned()), line));
        } else if c == '/' && chars.get(i + 1) == Some(&'*') {
            let open = line;
            i += 2;
            while i + 1 < chars.len() && !(chars[i] == '*' && chars[i + 1] == '/') {
                if chars[i] == '\n' {
                    line += 1;
                }
                i += 1;
            }
            if i + 1 >= chars.len() {
                return Err(err(open, "a /* comment is not closed".into()));
            }
            i += 2;
        } else if c == '-' && chars.get(i + 1) == Some(&'-') && chars.get(i + 2) == Some(&'>') {
            out.push((Tok::Arrow, line));
            i += 3;
        } else if c == '"' {
            let start = i;
            i += 1;
            while i < chars.len() && chars[i] != '"' {
                if chars[i] == '\\' {
                    i += 1;
                }
                if chars.get(i) == Some(&'\n') {
                    return Err(err(line, "a string runs past the end of its line".into()));
                }
                i += 1;
            }
            if i >= chars.len() {
                return Err(err(line, "a string is not closed".into()));
            }
            let raw: String = chars[start..=i].iter().collect();
            let s: String = serde_json::from_str(&raw)
                .map_err(|e| err(line, format!("bad string {raw}: {e}")))?;
            out.push((Tok::Str(s), line));
            i += 1;
        } else if c.is_ascii_digit()
            || (c == '.' && chars.get(i + 1).is_some_and(char::is_ascii_digit))
        {
            let start = i;
            while i < chars.len()
                && (chars[i].is_ascii_digit()
                    || chars[i] == '.'
                    || chars[i] == 'e'
                    || chars[i] == 'E'
                    || ((chars[i] == '-' || chars[i] == '+') && matches!(chars[i - 1], 'e' | 'E')))
            {
                i += 1;
            }
            let raw: String = chars[start..i].iter().collect();
            let v: f64 = raw
                .parse()
                .map_err(|_| err(line, format!("{raw} is not a number")))?;
            out.push((Tok::Num(v), line));
        } else if c.is_ascii_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len()
                && (chars[i].is_ascii_alphanumeric() || chars[i] == '_' || chars[i] == '.')
            {
                i += 1;
            }
            out.push((Tok::Ident(chars[start..i].iter().collect()), line));
        } else if "{}()|:~*,=-+/'".contains(c) {
            out.push((Tok::Punct(c), line));
            i += 1;
        } else {
            return Err(err(line, format!("unexpected character {c:?}")));
        }
    }
    Ok(out)
}

struct Parser {
    toks: Vec<(Tok, usize)>,
    pos: usize,
}

impl Parser {
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.pos).map(|t| &t.0)
    }
    fn peek_at(&self, k: usize) -> Option<&Tok> {
        self.toks.get(self.pos + k).map(|t| &t.0)
    }
    fn line(&self) -> usize {
        self.toks
            .get(self.pos)
            .or(self.toks.last())
            .map_or(1, |t| t.1)
    }
    fn err<T>(&self, message: impl Into<String>) -> Result<T, CgaError> {
        Err(CgaError {
            line: self.line(),
            message: message.into(),
        })
    }
    fn next(&mut self) -> Option<Tok> {
        let t = self.toks.get(self.pos).map(|t| t.0.clone());
        self.pos += 1;
        t
    }
    fn punct(&mut self, c: char) -> Result<(), CgaError> {
        match self.next() {
            Some(Tok::Punct(p)) if p == c => Ok(()),
            other => {
                self.pos -= 1;
                self.err(format!("expected {c:?}, found {other:?}"))
            }
        }
    }
    fn number(&mut self) -> Result<f64, CgaError> {
        let negative = self.peek() == Some(&Tok::Punct('-'));
        if negative {
            self.pos += 1;
        }
        match self.next() {
            Some(Tok::Num(v)) => Ok(if negative { -v } else { v }),
            other => {
                self.pos -= 1;
                self.err(format!("expected a number, found {other:?}"))
            }
        }
    }
    fn ident(&mut self) -> Result<String, CgaError> {
        match self.next() {
            Some(Tok::Ident(s)) => Ok(s),
            other => {
                self.pos -= 1;
                self.err(format!("expected a name, found {other:?}"))
            }
        }
    }
    /// Whether a rule starts here: `Name -->` or `Name(params) -->`.
    fn at_rule(&self) -> bool {
        if !matches!(self.peek(), Some(Tok::Ident(_))) {
            return false;
        }
        match self.peek_at(1) {
            Some(Tok::Arrow) => true,
            Some(Tok::Punct('(')) => {
                let mut k = 2;
                while let Some(t) = self.peek_at(k) {
                    match t {
                        Tok::Punct(')') => return self.peek_at(k + 1) == Some(&Tok::Arrow),
                        Tok::Ident(_) | Tok::Punct(',') => k += 1,
                        _ => return false,
                    }
                }
                false
            }
            _ => false,
        }
    }
}

#[derive(Default)]
struct Header {
    format: Option<u32>,
    document: Option<String>,
    photo: Option<String>,
    px: Option<(u32, u32)>,
    hash: Option<String>,
    mpp: Option<f64>,
    size: Option<[f64; 2]>,
    min_px: Option<f64>,
    materials: Vec<Material>,
}

fn header_line(h: &mut Header, text: &str) -> Result<(), String> {
    let Some((key, value)) = text.split_once(':') else {
        return Ok(());
    };
    let value = value.trim();
    let nums = |n: usize| -> Result<Vec<f64>, String> {
        let v: Vec<f64> = value
            .split_whitespace()
            .map(|s| {
                s.parse::<f64>()
                    .map_err(|_| format!("{key}: {s} is not a number"))
            })
            .collect::<Result<_, _>>()?;
        if v.len() == n {
            Ok(v)
        } else {
            Err(format!("{key}: expected {n} numbers"))
        }
    };
    let string = |s: &str| -> Result<String, String> {
        serde_json::from_str(s).map_err(|e| format!("{key}: {e}"))
    };
    match key.trim() {
        "facade-rules" => h.format = Some(nums(1)?[0] as u32),
        "document" => h.document = Some(string(value)?),
        "photo" => h.photo = Some(string(value)?),
        "photo-px" => {
            let v = nums(2)?;
            h.px = Some((v[0] as u32, v[1] as u32));
        }
        "content-hash" => h.hash = Some(value.to_owned()),
        "metres-per-px" => h.mpp = Some(nums(1)?[0]),
        "size-m" => {
            let v = nums(2)?;
            h.size = Some([v[0], v[1]]);
        }
        "min-shape-px" => h.min_px = Some(nums(1)?[0]),
        "material" => {
            let mut it = value.splitn(2, ' ');
            let id: u64 = it
                .next()
                .and_then(|s| s.parse().ok())
                .ok_or("material: expected an id")?;
            let rest = it.next().unwrap_or("").trim();
            let (kind, name) = if let Some(r) = rest.strip_prefix("plain ") {
                (MaterialKind::Plain, r)
            } else if let Some(r) = rest.strip_prefix("glass ") {
                // `glass IOR ROUGHNESS "name"`; files of the first format wrote one number, a
                // reflectivity of the old sky-mixing model, read as default glass.
                let numbers: Vec<&str> = r.split(' ').take_while(|w| !w.starts_with('"')).collect();
                let name = r[numbers.iter().map(|w| w.len() + 1).sum::<usize>()..].trim();
                let parse = |w: &str| {
                    w.parse::<f64>()
                        .map_err(|_| format!("material: {w} is not a number"))
                };
                let kind = match numbers[..] {
                    [ior, roughness] => MaterialKind::Glass {
                        ior: parse(ior)?,
                        roughness: parse(roughness)?,
                    },
                    [reflectivity] => {
                        parse(reflectivity)?;
                        MaterialKind::GLASS
                    }
                    _ => return Err("material: glass needs an ior and a roughness".into()),
                };
                (kind, name)
            } else {
                return Err("material: expected plain or glass".into());
            };
            h.materials.push(Material {
                id: MaterialId(id),
                name: string(name.trim())?,
                kind,
            });
        }
        _ => {}
    }
    Ok(())
}

/// Parses CGA text written by [`write_cga`] back into its grammar.
pub fn parse_cga(text: &str) -> Result<Grammar, CgaError> {
    let mut p = Parser {
        toks: tokenize(text)?,
        pos: 0,
    };
    let mut header = Header::default();
    let mut rules: Vec<Rule> = Vec::new();
    let mut instances: Option<usize> = None;
    while let Some(tok) = p.peek().cloned() {
        match tok {
            Tok::Comment(c) => {
                let line = p.line();
                if let Some(n) = c.strip_prefix("shapes:") {
                    instances = Some(n.trim().parse().map_err(|_| CgaError {
                        line,
                        message: format!("bad shape count {n:?}"),
                    })?);
                } else {
                    header_line(&mut header, &c).map_err(|message| CgaError { line, message })?;
                }
                p.pos += 1;
            }
            Tok::Ident(word) if word == "version" => {
                p.pos += 1;
                match p.next() {
                    Some(Tok::Str(_)) => {}
                    _ => return p.err("version needs a string"),
                }
            }
            Tok::Ident(word) if word == "attr" => {
                p.pos += 1;
                p.ident()?;
                p.punct('=')?;
                match p.next() {
                    Some(Tok::Str(_) | Tok::Num(_)) => {}
                    _ => return p.err("attr needs a string or a number"),
                }
            }
            Tok::Ident(_) if p.at_rule() => {
                let symbol = p.ident()?;
                if symbol == "PhotoTile" {
                    // The texturing helper: its body is fixed text, skipped.
                    p.pos += 1;
                    while p.peek().is_some() && !p.at_rule() {
                        p.pos += 1;
                    }
                    continue;
                }
                match p.next() {
                    Some(Tok::Arrow) => {}
                    _ => return p.err(format!("{symbol}: expected -->")),
                }
                let body = rule_body(&mut p, &header, &symbol)?;
                let line = p.line();
                rules.push(Rule {
                    symbol,
                    body,
                    instances: instances.take().ok_or(CgaError {
                        line,
                        message: "a rule needs a \"// shapes: N\" line before it".into(),
                    })?,
                });
            }
            other => return p.err(format!("unexpected {other:?}")),
        }
    }
    let missing = |what: &str| CgaError {
        line: 1,
        message: format!("the header has no {what} line"),
    };
    let (width_px, height_px) = header.px.ok_or_else(|| missing("photo-px"))?;
    let axiom = rules
        .first()
        .map(|r| r.symbol.clone())
        .ok_or_else(|| missing("rule after the"))?;
    Ok(Grammar {
        format: header.format.ok_or_else(|| missing("facade-rules"))?,
        source: GrammarSource {
            document: header.document.unwrap_or_default(),
            photo: header.photo.ok_or_else(|| missing("photo"))?.into(),
            width_px,
            height_px,
            content_hash: header.hash.ok_or_else(|| missing("content-hash"))?,
        },
        metres_per_px: header.mpp.ok_or_else(|| missing("metres-per-px"))?,
        size_m: header.size.ok_or_else(|| missing("size-m"))?,
        min_shape_px: header.min_px.ok_or_else(|| missing("min-shape-px"))?,
        materials: header.materials,
        axiom,
        rules,
    })
}

fn rule_body(p: &mut Parser, header: &Header, symbol: &str) -> Result<Body, CgaError> {
    let (mut depth, mut opacity, mut material, mut texture) = (0.0, 1.0, None, None);
    let mut split = None;
    while let Some(tok) = p.peek().cloned() {
        if p.at_rule() {
            break;
        }
        match tok {
            Tok::Comment(c) if c.starts_with("shapes:") => break,
            Tok::Comment(_) => p.pos += 1,
            Tok::Ident(op) => {
                p.pos += 1;
                p.punct('(')?;
                match op.as_str() {
                    "split" => {
                        let axis = match p.ident()?.as_str() {
                            "x" => Axis::X,
                            "y" => Axis::Y,
                            a => return p.err(format!("split({a}): only x and y are written")),
                        };
                        p.punct(')')?;
                        p.punct('{')?;
                        split = Some((axis, parts(p, axis)?));
                        p.punct('}')?;
                        continue;
                    }
                    "t" => {
                        p.number()?;
                        p.punct(',')?;
                        p.number()?;
                        p.punct(',')?;
                        depth = p.number()?;
                    }
                    "extrude" => depth = p.number()?,
                    "set" => {
                        let what = p.ident()?;
                        p.punct(',')?;
                        match (what.as_str(), p.next()) {
                            ("material.name", Some(Tok::Str(name))) => {
                                let m = header.materials.iter().find(|m| m.name == name);
                                material = Some(m.map(|m| m.id).ok_or(CgaError {
                                    line: p.line(),
                                    message: format!("material {name:?} is not in the header"),
                                })?);
                            }
                            ("material.opacity", Some(Tok::Num(v))) => opacity = v,
                            (
                                "material.ior" | "material.roughness" | "material.reflectivity",
                                Some(Tok::Num(_)),
                            ) => {}
                            (w, t) => return p.err(format!("set({w}, {t:?}) is not written here")),
                        }
                    }
                    "PhotoTile" => {
                        let mut v = [0.0; 4];
                        for (k, slot) in v.iter_mut().enumerate() {
                            if k > 0 {
                                p.punct(',')?;
                            }
                            *slot = p.number()?;
                        }
                        texture = Some(v);
                    }
                    other => {
                        return p.err(format!("{symbol}: operation {other} is not written here"));
                    }
                }
                p.punct(')')?;
            }
            other => return p.err(format!("{symbol}: unexpected {other:?}")),
        }
    }
    if let Some((axis, parts)) = split {
        return Ok(Body::Split { axis, parts });
    }
    let [u0, v0, u1, v1] = texture.ok_or(CgaError {
        line: p.line(),
        message: format!("{symbol}: a rule needs a split or a PhotoTile"),
    })?;
    let (w, h) = header
        .px
        .map_or((1.0, 1.0), |(w, h)| (f64::from(w), f64::from(h)));
    Ok(Body::Terminal(Terminal {
        depth_m: depth,
        material: material.unwrap_or(Material::PLAIN),
        opacity,
        texture_px: Rect::new(u0 * w, (1.0 - v1) * h, u1 * w, (1.0 - v0) * h),
    }))
}

fn parts(p: &mut Parser, axis: Axis) -> Result<Vec<Part>, CgaError> {
    let item = |p: &mut Parser| -> Result<Item, CgaError> {
        let floating = p.peek() == Some(&Tok::Punct('~'));
        if floating {
            p.pos += 1;
        }
        let size_m = p.number()?;
        p.punct(':')?;
        let symbol = p.ident()?;
        let sizing = if floating {
            Sizing::Floating
        } else {
            Sizing::Fixed
        };
        Ok(Item {
            symbol,
            size_m,
            sizing,
            reason: SizingReason::Filler,
        })
    };
    let mut out = Vec::new();
    loop {
        if p.peek() == Some(&Tok::Punct('{')) {
            p.pos += 1;
            let mut items = vec![item(p)?];
            while p.peek() == Some(&Tok::Punct('|')) {
                p.pos += 1;
                items.push(item(p)?);
            }
            p.punct('}')?;
            p.punct('*')?;
            if axis == Axis::Y {
                items.reverse();
            }
            out.push(Part::Repeat(items));
        } else {
            out.push(Part::One(item(p)?));
        }
        if p.peek() == Some(&Tok::Punct('|')) {
            p.pos += 1;
        } else {
            break;
        }
    }
    if axis == Axis::Y {
        out.reverse();
    }
    // Reasons are not written; they follow from the structure as extraction decides them.
    let any_repeat = out.iter().any(|p| matches!(p, Part::Repeat(_)));
    for part in &mut out {
        let repeated = matches!(part, Part::Repeat(_));
        let items: &mut [Item] = match part {
            Part::One(i) => std::slice::from_mut(i),
            Part::Repeat(items) => items,
        };
        for i in items {
            i.reason = match (i.sizing, repeated, any_repeat) {
                (Sizing::Floating, true, _) => SizingReason::Repeated,
                (Sizing::Floating, false, _) => SizingReason::Filler,
                (Sizing::Fixed, _, true) => SizingReason::BesideRepeat,
                (Sizing::Fixed, _, false) => SizingReason::Element,
            };
        }
    }
    Ok(out)
}
