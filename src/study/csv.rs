//! A strict RFC 4180 reader and the field quoting its writer needs. Each
//! field remembers the line and column where it starts, so a bad value in a
//! 40 000-row result file is reported where a person can find it. Accepted
//! beyond the RFC: LF line ends (not only CRLF) and a leading UTF-8 BOM
//! (Excel writes one).

use super::StudyError;

#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    pub text: String,
    /// 1-based line of the field's first character.
    pub line: usize,
    /// 1-based column (in characters) of the field's first character.
    pub column: usize,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// 1-based line the record starts on.
    pub line: usize,
    pub fields: Vec<Field>,
}

/// Quotes a field when it holds a comma, quote, CR or LF (RFC 4180 §2.6-7).
pub fn quote_field(field: &str) -> String {
    if field.contains([',', '"', '\r', '\n']) {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field.to_string()
    }
}

/// Splits CSV text into records. A final line end is optional; a blank
/// line yields a record with one empty field (callers skip those).
pub fn parse_records(file: &str, text: &str) -> Result<Vec<Record>, StudyError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let err = |line, column, reason: &str| StudyError::Csv {
        file: file.to_string(),
        line,
        column,
        reason: reason.to_string(),
    };
    let mut records = Vec::new();
    let mut chars = text.chars().peekable();
    let (mut line, mut column) = (1usize, 1usize);
    if chars.peek().is_none() {
        return Ok(records);
    }
    loop {
        let mut record = Record {
            line,
            fields: Vec::new(),
        };
        // One record: fields separated by commas, ended by a line end or EOF.
        let at_end = loop {
            let mut field = Field {
                text: String::new(),
                line,
                column,
            };
            if chars.peek() == Some(&'"') {
                chars.next();
                column += 1;
                loop {
                    match chars.next() {
                        None => {
                            return Err(err(
                                field.line,
                                field.column,
                                "quoted field is never closed",
                            ))
                        }
                        Some('"') if chars.peek() == Some(&'"') => {
                            chars.next();
                            column += 2;
                            field.text.push('"');
                        }
                        Some('"') => {
                            column += 1;
                            break;
                        }
                        Some('\n') => {
                            line += 1;
                            column = 1;
                            field.text.push('\n');
                        }
                        Some(c) => {
                            column += 1;
                            field.text.push(c);
                        }
                    }
                }
                match chars.peek() {
                    None | Some(',' | '\n' | '\r') => {}
                    Some(_) => return Err(err(line, column, "text after a closing quote")),
                }
            } else {
                while let Some(&c) = chars.peek() {
                    match c {
                        ',' | '\n' | '\r' => break,
                        '"' => return Err(err(line, column, "quote inside an unquoted field")),
                        _ => {
                            chars.next();
                            column += 1;
                            field.text.push(c);
                        }
                    }
                }
            }
            record.fields.push(field);
            match chars.next() {
                Some(',') => column += 1,
                Some('\r') => {
                    if chars.next_if_eq(&'\n').is_none() {
                        return Err(err(
                            line,
                            column,
                            "carriage return not followed by a line feed",
                        ));
                    }
                    line += 1;
                    column = 1;
                    break chars.peek().is_none();
                }
                Some('\n') => {
                    line += 1;
                    column = 1;
                    break chars.peek().is_none();
                }
                None => break true,
                Some(_) => unreachable!("fields stop only at a comma, a line end or EOF"),
            }
        };
        records.push(record);
        if at_end {
            return Ok(records);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texts(records: &[Record]) -> Vec<Vec<&str>> {
        records
            .iter()
            .map(|r| r.fields.iter().map(|f| f.text.as_str()).collect())
            .collect()
    }

    #[test]
    fn parse_handles_quotes_embedded_line_ends_and_crlf() {
        let text = "a,b,c\r\n\"x,1\",\"he said \"\"hi\"\"\",\"two\nlines\"\r\nlast,,\n";
        let records = parse_records("t.csv", text).unwrap();
        assert_eq!(
            texts(&records),
            vec![
                vec!["a", "b", "c"],
                vec!["x,1", "he said \"hi\"", "two\nlines"],
                vec!["last", "", ""]
            ]
        );
        assert_eq!(records[2].line, 4, "the embedded LF counts as a line");
    }

    #[test]
    fn parse_strips_a_bom_and_allows_no_final_line_end() {
        let records = parse_records("t.csv", "\u{feff}h1,h2\n1,2").unwrap();
        assert_eq!(texts(&records), vec![vec!["h1", "h2"], vec!["1", "2"]]);
    }

    #[test]
    fn parse_rejects_unclosed_quote_with_its_position() {
        let e = parse_records("r.csv", "a,b\n1,\"open\n").unwrap_err();
        assert_eq!(
            e,
            StudyError::Csv {
                file: "r.csv".into(),
                line: 2,
                column: 3,
                reason: "quoted field is never closed".into()
            }
        );
    }

    #[test]
    fn parse_rejects_stray_quote_and_text_after_quote() {
        let e = parse_records("r.csv", "a,b\n1,x\"y\n").unwrap_err();
        assert!(
            matches!(
                e,
                StudyError::Csv {
                    line: 2,
                    column: 4,
                    ..
                }
            ),
            "{e:?}"
        );
        let e = parse_records("r.csv", "\"a\"b\n").unwrap_err();
        assert!(
            matches!(
                e,
                StudyError::Csv {
                    line: 1,
                    column: 4,
                    ..
                }
            ),
            "{e:?}"
        );
    }

    #[test]
    fn quote_field_round_trips_through_the_parser() {
        for s in ["plain", "com,ma", "qu\"ote", "line\r\nend", ""] {
            let records = parse_records("t.csv", &format!("{},x\r\n", quote_field(s))).unwrap();
            assert_eq!(records[0].fields[0].text, s);
        }
    }
}
