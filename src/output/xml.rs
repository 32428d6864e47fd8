//! Text written into XML documents: the FMU's model description and the JSBSim exports carry
//! user strings (scenario names, file paths, provenance) in attributes and in comments.

/// Text for an attribute value or element content: `& < > "` as entities.
pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Text for the body of a comment: XML allows no `--` inside one and no `-` just before its
/// end, both of which a path or a name may hold; a space goes between such hyphens.
pub fn comment(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if c == '-' && out.ends_with('-') {
            out.push(' ');
        }
        out.push(c);
    }
    if out.ends_with('-') {
        out.push(' ');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn special_characters_become_entities() {
        assert_eq!(escape(r#"a<b>&"c""#), "a&lt;b&gt;&amp;&quot;c&quot;");
    }

    #[test]
    fn comment_text_holds_no_double_hyphen() {
        let text = comment("run--3---x-");
        assert_eq!(text, "run- -3- - -x- ");
        assert!(!text.contains("--") && !text.ends_with('-'));
        assert_eq!(
            comment("M = 0.5, k in [0.005, 0.5]"),
            "M = 0.5, k in [0.005, 0.5]"
        );
    }
}
