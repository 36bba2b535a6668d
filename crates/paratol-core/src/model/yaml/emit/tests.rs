//! Tests of `yaml::emit`: the emitted text reads back to the same tree, and the
//! parser finds every node where the token table says it is.

use super::*;
use crate::model::yaml::tree::{parse, Origin};

const DOC: &str =
    "b: {y: [1, [2, 3]], x: []}\na: 'q\"\\\\ \u{2028}'\nc:\n  - {k: 1e-5}\n  - .inf\nd: {}\n";

#[test]
fn emitted_text_reads_back_to_the_same_tree() {
    let n = parse(DOC, Origin::File(0)).unwrap();
    let e = emit(&n);
    assert_eq!(parse(&e.text, Origin::File(0)).unwrap(), n, "{}", e.text);
    // The canonical text differs from the emitted one only in order.
    let c = canonical(&n);
    assert!(c.starts_with("\"a\":"), "{c}");
    let back = parse(&c, Origin::File(0)).unwrap();
    assert_eq!(back.get("c"), n.get("c"));
}

use proptest::prelude::*;

fn leaf(s: Scalar) -> Node {
    Node {
        value: Value::Scalar(s),
        origin: Origin::File(0),
    }
}

fn node_strategy() -> impl Strategy<Value = Node> {
    let scalar = prop_oneof![
        Just(Scalar::Null),
        any::<bool>().prop_map(Scalar::Bool),
        any::<i64>().prop_map(Scalar::Int),
        any::<f64>().prop_map(Scalar::Float),
        "[ -~\u{80}-\u{3000}\n\t]{0,8}".prop_map(Scalar::Str),
    ];
    scalar.prop_map(leaf).prop_recursive(4, 40, 5, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..5).prop_map(|v| Node {
                value: Value::Seq(v),
                origin: Origin::File(0),
            }),
            prop::collection::btree_map("[a-z?*\\\\\"' :#-]{0,6}", inner, 0..5).prop_map(|m| {
                Node {
                    value: Value::Map(m.into_iter().collect()),
                    origin: Origin::File(0),
                }
            }),
        ]
    })
}

proptest! {
    /// Any tree reads back the same, and the parser finds each key and value
    /// where the token table says it is (the position errors are traced by).
    #[test]
    fn emitted_trees_read_back_and_the_parser_agrees_on_positions(n in node_strategy()) {
        let root = Node { value: Value::Map(vec![("k".into(), n)]), origin: Origin::File(0) };
        let e = emit(&root);
        let back = parse(&e.text, Origin::File(0)).unwrap();
        // NaN is not equal to itself: compare the canonical texts.
        prop_assert_eq!(canonical(&back), canonical(&root), "{}", e.text);
        for t in &e.tokens {
            let path = e.path(t);
            // A list's later dashes carry the list's path but are not where it starts.
            let later_dash = t.role == Role::Value
                && matches!(root.at(&path).map(|n| &n.value), Some(Value::Seq(_)))
                && e.tokens.iter().any(|o| e.path(o) == path && o.role == t.role
                    && (o.line, o.column) < (t.line, t.column));
            if later_dash {
                continue;
            }
            let at = crate::model::yaml::seek::position(&e.text, &path, t.role);
            prop_assert_eq!(at.map(|l| (l.line, l.column)), Some((t.line, t.column)),
                "{:?} in\n{}", t, e.text);
        }
    }
}

#[test]
fn every_node_has_a_position_of_its_own() {
    let n = parse(DOC, Origin::File(0)).unwrap();
    let e = emit(&n);
    let mut seen = std::collections::HashSet::new();
    for t in &e.tokens {
        assert!(
            seen.insert((t.line, t.column)),
            "{t:?} twice in\n{}",
            e.text
        );
    }
    let y1 = [Seg::Key("b".into()), Seg::Key("y".into()), Seg::Index(1)];
    let t = e.tokens.iter().find(|t| e.path(t) == y1).unwrap();
    assert_eq!(e.path(e.token_at(t.line, t.column).unwrap()), y1);
}
