//! Test helper: a strict, minimal XML well-formedness check (tag stack, quoted attributes,
//! entities, one root element, no stray `<`, `>` or `&` in text).

fn entity_len(s: &str) -> Result<usize, String> {
    for e in ["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"] {
        if s.starts_with(e) {
            return Ok(e.len());
        }
    }
    if let Some(rest) = s.strip_prefix("&#") {
        let end = rest.find(';').ok_or("unterminated character reference")?;
        let body = &rest[..end];
        let ok = match body.strip_prefix('x') {
            Some(h) => !h.is_empty() && h.chars().all(|c| c.is_ascii_hexdigit()),
            None => !body.is_empty() && body.chars().all(|c| c.is_ascii_digit()),
        };
        if ok {
            return Ok(end + 3);
        }
    }
    Err(format!("bad entity at {:?}", &s[..s.len().min(12)]))
}

fn is_name_start(c: char) -> bool {
    c.is_ascii_alphabetic() || c == '_' || c == ':'
}

fn is_name_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '_' | ':' | '-' | '.')
}

fn name_len(s: &str) -> usize {
    let mut n = 0;
    for (i, c) in s.char_indices() {
        if (i == 0 && !is_name_start(c)) || (i > 0 && !is_name_char(c)) {
            break;
        }
        n = i + c.len_utf8();
    }
    n
}

/// `Ok(())` when `doc` is well-formed XML with a single root element.
pub(crate) fn check_xml(doc: &str) -> Result<(), String> {
    let mut stack: Vec<&str> = Vec::new();
    let mut roots = 0;
    let mut i = 0;
    let b = doc.as_bytes();
    while i < doc.len() {
        let rest = &doc[i..];
        match b[i] {
            b'<' => {
                if rest.starts_with("<?") {
                    let end = rest.find("?>").ok_or("unterminated <?")?;
                    if !stack.is_empty() || roots > 0 {
                        return Err("processing instruction after the root".into());
                    }
                    i += end + 2;
                } else if let Some(body) = rest.strip_prefix("<!--") {
                    let end = body.find("-->").ok_or("unterminated comment")?;
                    if body[..end].contains("--") {
                        return Err("'--' inside a comment".into());
                    }
                    i += 4 + end + 3;
                } else if let Some(r) = rest.strip_prefix("</") {
                    let n = name_len(r);
                    let name = &r[..n];
                    let after = r[n..].trim_start();
                    if n == 0 || !after.starts_with('>') {
                        return Err(format!("bad end tag at {i}"));
                    }
                    match stack.pop() {
                        Some(open) if open == name => {}
                        other => return Err(format!("</{name}> closes {other:?} at {i}")),
                    }
                    i += 2 + (r.len() - after.len()) + 1;
                } else {
                    let r = &rest[1..];
                    let n = name_len(r);
                    if n == 0 {
                        return Err(format!("bad tag name at {i}"));
                    }
                    let name = &r[..n];
                    if stack.is_empty() {
                        roots += 1;
                        if roots > 1 {
                            return Err("more than one root element".into());
                        }
                    }
                    let mut j = i + 1 + n;
                    let mut seen: Vec<&str> = Vec::new();
                    loop {
                        let t = &doc[j..];
                        let trimmed = t.trim_start();
                        let had_space = trimmed.len() < t.len();
                        j += t.len() - trimmed.len();
                        if trimmed.starts_with("/>") {
                            j += 2;
                            break;
                        }
                        if trimmed.starts_with('>') {
                            stack.push(name);
                            j += 1;
                            break;
                        }
                        if !had_space {
                            return Err(format!("missing space before attribute at {j}"));
                        }
                        let an = name_len(trimmed);
                        if an == 0 {
                            return Err(format!("bad attribute at {j}: {:?}", &trimmed[..trimmed.len().min(20)]));
                        }
                        let aname = &trimmed[..an];
                        if seen.contains(&aname) {
                            return Err(format!("duplicate attribute {aname}"));
                        }
                        seen.push(aname);
                        let t2 = trimmed[an..].trim_start();
                        let t2 = t2
                            .strip_prefix('=')
                            .ok_or(format!("attribute {aname} without ="))?
                            .trim_start();
                        let q = t2.chars().next().ok_or("end of input in a tag")?;
                        if q != '"' && q != '\'' {
                            return Err(format!("unquoted attribute {aname}"));
                        }
                        let val_end = t2[1..].find(q).ok_or("unterminated attribute value")?;
                        let val = &t2[1..1 + val_end];
                        if val.contains('<') {
                            return Err(format!("'<' in attribute {aname}"));
                        }
                        let mut k = 0;
                        while let Some(p) = val[k..].find('&') {
                            k += p;
                            k += entity_len(&val[k..])?;
                        }
                        j = doc.len() - (t2.len() - 1 - val_end - 1);
                    }
                    i = j;
                }
            }
            b'&' => {
                if stack.is_empty() {
                    return Err("text outside the root".into());
                }
                i += entity_len(rest)?;
            }
            b'>' => return Err(format!("unescaped '>' in text at {i}")),
            c => {
                if stack.is_empty() && !c.is_ascii_whitespace() {
                    return Err(format!("text outside the root at {i}"));
                }
                i += rest.chars().next().map_or(1, char::len_utf8);
            }
        }
    }
    if let Some(open) = stack.last() {
        return Err(format!("<{open}> not closed"));
    }
    if roots != 1 {
        return Err("no root element".into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::check_xml;

    #[test]
    fn accepts_good_and_rejects_bad() {
        assert!(
            check_xml(r#"<?xml version="1.0"?><svg a="1"><g><text x='2'>a &amp; b</text></g><!-- c --></svg>"#).is_ok()
        );
        assert!(check_xml("<svg><g></svg>").is_err());
        assert!(check_xml("<svg><g/></svg><svg/>").is_err());
        assert!(check_xml("<svg>a < b</svg>").is_err());
        assert!(check_xml("<svg>a & b</svg>").is_err());
        assert!(check_xml("<svg>a > b</svg>").is_err());
        assert!(check_xml(r#"<svg a="x<y"/>"#).is_err());
        assert!(check_xml(r#"<svg a=1/>"#).is_err());
        assert!(check_xml(r#"<svg a="1" a="2"/>"#).is_err());
        assert!(check_xml(r#"<svg a="1"b="2"/>"#).is_err());
        assert!(check_xml("<svg>").is_err());
        assert!(check_xml("").is_err());
    }
}
