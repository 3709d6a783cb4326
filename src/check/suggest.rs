//! "Did you mean ...?": the closest candidates to a misspelt name (strsim).

/// Help naming up to three candidates close to `name`, or `None` when none is close.
///
/// ```
/// use pile::check::did_you_mean;
/// let help = did_you_mean("smalest_footprint", ["smallest_footprint", "tallest"]);
/// assert_eq!(help.as_deref(), Some("did you mean `smallest_footprint`?"));
/// ```
pub fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<String> {
    let close = closest(name, candidates);
    match close.as_slice() {
        [] => None,
        [one] => Some(format!("did you mean `{one}`?")),
        [init @ .., last] => {
            let init: Vec<String> = init.iter().map(|c| format!("`{c}`")).collect();
            Some(format!("did you mean {} or `{last}`?", init.join(", ")))
        }
    }
}

/// The candidates close to `name`, closest first, at most three, without duplicates.
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Vec<&'a str> {
    let mut scored: Vec<(usize, i64, &str)> = candidates
        .into_iter()
        .filter(|c| *c != name)
        .filter_map(|c| {
            let distance = strsim::damerau_levenshtein(name, c);
            let similarity = strsim::jaro_winkler(name, c);
            let limit = (name.chars().count().max(c.chars().count()) / 3).max(1);
            let close = distance <= limit || similarity >= 0.88;
            close.then_some((distance, -(similarity * 1000.0) as i64, c))
        })
        .collect();
    scored.sort();
    scored.dedup_by(|a, b| a.2 == b.2);
    scored.into_iter().take(3).map(|(_, _, c)| c).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn far_names_are_not_suggested() {
        assert_eq!(did_you_mean("ratio", ["units", "scene"]), None);
    }

    #[test]
    fn several_close_names_are_listed_closest_first() {
        let help = did_you_mean("pushs", ["pushes", "push", "grasps"]).unwrap();
        assert_eq!(help, "did you mean `pushes` or `push`?");
    }
}
