//! The document model every result lays itself out in, and its two renderers. A [`Doc`] is a
//! list of blocks — headings, prose, lists, tables, preformatted text, notes and figures — built
//! by the result's own type (`Summary::doc`, `CompareReport::doc`, …). [`markdown`] draws any
//! document as Markdown (what the CLI prints and the `.md` files hold); [`html`] draws the same
//! document as an HTML fragment (what the report assembles). Neither knows any result.
//!
//! Prose and table cells are [`Text`]: plain text with two inline marks, `` `code` `` and
//! `**bold**`, which Markdown keeps as written and HTML turns into `<code>` and `<b>`.
//!
//! Figures are drawn data: a [`Figure`] holds one [`Plot`], a kind from `crate::figures`
//! (lines, dots with median and IQR, survival curves, grids, spreads against a reference,
//! animations), which turns its own data into SVG. Markdown has no pictures, so it leaves
//! figures out; every number a figure draws is also in a table or the prose beside it, or in
//! the result file.

pub mod figures;
pub mod fmt;
pub mod group;
pub mod html;
pub mod markdown;
pub mod palette;

/// Inline text: plain, with `` `code` `` and `**bold**` marks.
pub type Text = String;

/// How a note or a cell reads: neutral, good, bad, not run, a warning, or "no data yet".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Tone {
    #[default]
    Plain,
    Pass,
    Fail,
    NotRun,
    Warn,
    NoData,
    /// Something could not be read or drawn.
    Error,
}

/// One table cell.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Cell {
    pub text: Text,
    pub tone: Tone,
    /// A longer explanation (HTML shows it on hover; Markdown leaves it out).
    pub title: Option<String>,
}

impl Cell {
    pub fn toned(text: impl Into<Text>, tone: Tone) -> Self {
        Cell { text: text.into(), tone, title: None }
    }
}

impl<T: Into<Text>> From<T> for Cell {
    fn from(t: T) -> Self {
        Cell { text: t.into(), tone: Tone::Plain, title: None }
    }
}

/// A table: column headings and rows of cells.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Table {
    pub head: Vec<Text>,
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    pub fn new<S: Into<Text>>(head: impl IntoIterator<Item = S>) -> Self {
        Table { head: head.into_iter().map(Into::into).collect(), rows: Vec::new() }
    }

    /// This table with neighbouring rows that differ only by one number (a seed, an index) shown
    /// as one row ([`group::group_rows`]).
    pub fn grouped(&self) -> Table {
        group::group_rows(self)
    }

    /// Append a row of plain cells.
    pub fn row<C: Into<Cell>>(&mut self, cells: impl IntoIterator<Item = C>) -> &mut Self {
        self.rows.push(cells.into_iter().map(Into::into).collect());
        self
    }
}

/// Something a figure draws: one kind of plot with its data.
pub trait Plot {
    /// The kind's name (`"lines"`, `"dots"`, …).
    fn kind(&self) -> &'static str;
    /// The drawing as one SVG document, or why it cannot be drawn.
    fn svg(&self) -> Result<String, String>;
}

/// A captioned plot; `id` names it in the page (`data-figure`).
pub struct Figure {
    pub id: String,
    pub caption: Text,
    pub plot: Box<dyn Plot>,
}

impl Figure {
    pub fn new(id: impl Into<String>, caption: impl Into<Text>, plot: impl Plot + 'static) -> Self {
        Figure { id: id.into(), caption: caption.into(), plot: Box::new(plot) }
    }
}

impl std::fmt::Debug for Figure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Figure({}, {})", self.id, self.plot.kind())
    }
}

/// One block of a document.
#[derive(Debug)]
pub enum Block {
    /// Level 1 is the document's title.
    Heading(u8, Text),
    Para(Text),
    List(Vec<Text>),
    Table(Table),
    /// Preformatted text, shown as written.
    Pre(String),
    /// A picture drawn in characters (an ASCII map) with its lead-in, for readers of the Markdown:
    /// HTML leaves both out, since a figure beside them draws the same.
    TextMap(Text, String),
    Note(Tone, Text),
    /// Figures side by side where the page is wide enough.
    Figures(Vec<Figure>),
}

/// A document.
#[derive(Debug, Default)]
pub struct Doc {
    pub blocks: Vec<Block>,
}

impl Doc {
    pub fn new() -> Self {
        Doc::default()
    }

    /// Whether any part of the document stands in for a result it could not read ("no data yet").
    pub fn lacks_data(&self) -> bool {
        self.blocks.iter().any(|b| matches!(b, Block::Note(Tone::NoData, _)))
    }

    pub fn heading(&mut self, level: u8, text: impl Into<Text>) -> &mut Self {
        self.push(Block::Heading(level, text.into()))
    }

    pub fn para(&mut self, text: impl Into<Text>) -> &mut Self {
        self.push(Block::Para(text.into()))
    }

    pub fn list<S: Into<Text>>(&mut self, items: impl IntoIterator<Item = S>) -> &mut Self {
        self.push(Block::List(items.into_iter().map(Into::into).collect()))
    }

    pub fn table(&mut self, t: Table) -> &mut Self {
        self.push(Block::Table(t))
    }

    pub fn pre(&mut self, text: impl Into<String>) -> &mut Self {
        self.push(Block::Pre(text.into()))
    }

    pub fn text_map(&mut self, lead: impl Into<Text>, map: impl Into<String>) -> &mut Self {
        self.push(Block::TextMap(lead.into(), map.into()))
    }

    pub fn note(&mut self, tone: Tone, text: impl Into<Text>) -> &mut Self {
        self.push(Block::Note(tone, text.into()))
    }

    pub fn figure(&mut self, f: Figure) -> &mut Self {
        self.push(Block::Figures(vec![f]))
    }

    pub fn figures(&mut self, f: Vec<Figure>) -> &mut Self {
        if f.is_empty() {
            return self;
        }
        self.push(Block::Figures(f))
    }

    pub fn push(&mut self, b: Block) -> &mut Self {
        self.blocks.push(b);
        self
    }

    /// Append every block of `other`.
    pub fn append(&mut self, other: Doc) -> &mut Self {
        self.blocks.extend(other.blocks);
        self
    }

    /// The tables, in order (for tests and counts).
    pub fn tables(&self) -> impl Iterator<Item = &Table> {
        self.blocks.iter().filter_map(|b| match b {
            Block::Table(t) => Some(t),
            _ => None,
        })
    }

    /// The figures, in order.
    pub fn figure_list(&self) -> impl Iterator<Item = &Figure> {
        self.blocks.iter().flat_map(|b| match b {
            Block::Figures(f) => f.as_slice(),
            _ => &[],
        })
    }
}

/// The note a section shows for a missing, outdated or unreadable file: what to run.
pub fn run_to_fill(command: &str, problem: Option<&str>) -> Doc {
    let mut d = Doc::new();
    if let Some(p) = problem {
        d.note(Tone::Error, p.to_string());
    }
    d.note(Tone::NoData, format!("no data yet: run `{command}`"));
    d
}
