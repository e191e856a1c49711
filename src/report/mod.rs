//! The whole-pipeline report: a JSON model rendered as HTML and Markdown.
