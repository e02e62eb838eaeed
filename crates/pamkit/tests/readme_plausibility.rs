//! The README's plausibility table is the code's ([`pamkit::plausibility::RULES`]): a range
//! changed in one place and not the other fails here.

#[test]
fn the_readme_prints_the_plausibility_rules_of_the_code() {
    let readme = include_str!("../../../README.md");
    let start = "<!-- plausibility table: generated from pamkit::plausibility::markdown_table -->\n";
    let end = "<!-- end of plausibility table -->";
    let from = readme
        .find(start)
        .expect("the README has the plausibility table's start marker")
        + start.len();
    let to = readme[from..].find(end).expect("and its end marker") + from;
    let want = pamkit::plausibility::markdown_table();
    assert_eq!(&readme[from..to], want, "replace the README's table with:\n{want}");
}
