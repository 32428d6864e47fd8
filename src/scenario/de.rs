//! A serde deserializer over a parsed [`toml::Table`] whose errors keep their structure: the
//! dotted path of the offending key and whether a key was unknown, missing or of the wrong
//! type. (`toml`'s own errors carry that only inside their rendered text.)
//!
//! Enums are read from a string (a unit variant), from a table with one key naming the variant
//! (`[motion.pitching]`), or from a table with a [`TAG`] key naming the variant whose other keys
//! are the variant's fields (`[motion]` with `kind = "pitch"`). In the last form errors inside
//! the variant carry the table's path, without the variant's name. A table that is neither
//! (no tag, and not one key holding a table) is reported as missing its tag.

use std::fmt;

use serde::de::value::{MapAccessDeserializer, SeqDeserializer, StrDeserializer};
use serde::de::{
    self, DeserializeOwned, DeserializeSeed, EnumAccess, IntoDeserializer, MapAccess,
    VariantAccess, Visitor,
};
use serde::forward_to_deserialize_any;
use toml::Value;

/// The key that names the variant of an enum written as a table of the variant's fields.
pub(super) const TAG: &str = "kind";

/// What went wrong, and where in the document.
#[derive(Debug)]
pub(super) struct DeError {
    /// Keys from the root to the table or value the error is about.
    pub path: Vec<String>,
    /// The kind of error.
    pub kind: DeErrorKind,
}

/// The kinds of deserialization error the scenario layer reports differently.
#[derive(Debug)]
pub(super) enum DeErrorKind {
    /// A key the table does not have (the path names the table).
    UnknownField {
        field: String,
        expected: &'static [&'static str],
        /// The variant, if the table is an enum's tagged table (see [`TAG`]).
        variant: Option<&'static str>,
    },
    /// A required key is absent (the path names the table).
    MissingField(&'static str),
    /// Anything else: wrong type, unknown variant, rejected value (the path names the value).
    Invalid(String),
}

impl de::Error for DeError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        Self::new(DeErrorKind::Invalid(msg.to_string()))
    }

    fn unknown_field(field: &str, expected: &'static [&'static str]) -> Self {
        Self::new(DeErrorKind::UnknownField {
            field: field.to_owned(),
            expected,
            variant: None,
        })
    }

    fn missing_field(field: &'static str) -> Self {
        Self::new(DeErrorKind::MissingField(field))
    }
}

impl DeError {
    fn new(kind: DeErrorKind) -> Self {
        Self {
            path: Vec::new(),
            kind,
        }
    }

    fn within(mut self, key: &str) -> Self {
        self.path.insert(0, key.to_owned());
        self
    }

    /// Names `variant` in an unknown-field error about the tagged table itself, so that the
    /// message can say which kind's fields were expected.
    fn in_variant(mut self, variant: Option<&'static str>) -> Self {
        if let (true, DeErrorKind::UnknownField { variant: slot, .. }) =
            (self.path.is_empty(), &mut self.kind)
        {
            *slot = variant;
        }
        self
    }
}

impl fmt::Display for DeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "at `{}`: {:?}", self.path.join("."), self.kind)
    }
}

impl std::error::Error for DeError {}

/// Deserializes `T` from a parsed document.
pub(super) fn from_table<T: DeserializeOwned>(table: &toml::Table) -> Result<T, DeError> {
    T::deserialize(TableDeserializer(table))
}

struct TableDeserializer<'a>(&'a toml::Table);

impl<'de> de::Deserializer<'de> for TableDeserializer<'_> {
    type Error = DeError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        visitor.visit_map(TableAccess {
            entries: self.0.iter(),
            value: None,
        })
    }

    forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map struct enum identifier
        ignored_any
    }
}

/// Walks a table, remembering the key of the value being deserialized so that errors inside
/// it are prefixed with that key.
struct TableAccess<'a> {
    entries: toml::map::Iter<'a, String, Value>,
    value: Option<(&'a str, &'a Value)>,
}

impl<'de> MapAccess<'de> for TableAccess<'_> {
    type Error = DeError;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, DeError> {
        match self.entries.next() {
            Some((key, value)) => {
                let key: &str = key;
                self.value = Some((key, value));
                let key: StrDeserializer<'_, DeError> = key.into_deserializer();
                seed.deserialize(key).map(Some)
            }
            None => Ok(None),
        }
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, DeError> {
        let (key, value) = self
            .value
            .take()
            .ok_or_else(|| de::Error::custom("a value was requested before its key"))?;
        seed.deserialize(ValueDeserializer(value))
            .map_err(|error| error.within(key))
    }
}

struct ValueDeserializer<'a>(&'a Value);

impl<'de> IntoDeserializer<'de, DeError> for ValueDeserializer<'_> {
    type Deserializer = Self;

    fn into_deserializer(self) -> Self {
        self
    }
}

impl<'de> de::Deserializer<'de> for ValueDeserializer<'_> {
    type Error = DeError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        match self.0 {
            Value::String(s) => visitor.visit_str(s),
            Value::Integer(i) => visitor.visit_i64(*i),
            Value::Float(x) => visitor.visit_f64(*x),
            Value::Boolean(b) => visitor.visit_bool(*b),
            Value::Datetime(d) => visitor.visit_string(d.to_string()),
            Value::Array(items) => {
                SeqDeserializer::new(items.iter().map(ValueDeserializer)).deserialize_any(visitor)
            }
            Value::Table(table) => TableDeserializer(table).deserialize_any(visitor),
        }
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        visitor.visit_some(self)
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, DeError> {
        match self.0 {
            Value::String(s) => {
                let variant: StrDeserializer<'_, DeError> = s.as_str().into_deserializer();
                visitor.visit_enum(variant)
            }
            Value::Table(table) => match table.get(TAG) {
                Some(tag) => visitor.visit_enum(TaggedTable {
                    tag: tag.clone(),
                    variants,
                    fields: table
                        .iter()
                        .filter(|(key, _)| key.as_str() != TAG)
                        .map(|(key, value)| (key.clone(), value.clone()))
                        .collect(),
                }),
                None if is_variant_table(table) => {
                    visitor.visit_enum(MapAccessDeserializer::new(TableAccess {
                        entries: table.iter(),
                        value: None,
                    }))
                }
                None => Err(<DeError as de::Error>::missing_field(TAG)),
            },
            _ => self.deserialize_any(visitor),
        }
    }

    forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        unit unit_struct newtype_struct seq tuple tuple_struct map struct identifier ignored_any
    }
}

/// Whether a table without a [`TAG`] is an enum written as one key naming the variant whose
/// value is the table of the variant's fields; any other table is taken as a tagged table whose
/// tag is missing.
fn is_variant_table(table: &toml::Table) -> bool {
    table.len() == 1 && table.values().all(Value::is_table)
}

/// An enum written as a table whose [`TAG`] names the variant and whose other keys are the
/// variant's fields.
struct TaggedTable {
    tag: Value,
    variants: &'static [&'static str],
    fields: toml::Table,
}

impl<'de> EnumAccess<'de> for TaggedTable {
    type Error = DeError;
    type Variant = TaggedFields;

    fn variant_seed<S: DeserializeSeed<'de>>(
        self,
        seed: S,
    ) -> Result<(S::Value, TaggedFields), DeError> {
        let Value::String(name) = &self.tag else {
            return Err(<DeError as de::Error>::custom(format!(
                "expected a string naming the kind, found {}",
                self.tag.type_str()
            ))
            .within(TAG));
        };
        let deserializer: StrDeserializer<'_, DeError> = name.as_str().into_deserializer();
        let variant = seed
            .deserialize(deserializer)
            .map_err(|error| error.within(TAG))?;
        Ok((
            variant,
            TaggedFields {
                variant: self.variants.iter().copied().find(|&known| known == name),
                fields: self.fields,
            },
        ))
    }
}

/// The fields of a [`TaggedTable`]'s variant.
struct TaggedFields {
    variant: Option<&'static str>,
    fields: toml::Table,
}

impl<'de> VariantAccess<'de> for TaggedFields {
    type Error = DeError;

    fn unit_variant(self) -> Result<(), DeError> {
        match self.fields.keys().next() {
            Some(field) => {
                Err(<DeError as de::Error>::unknown_field(field, &[]).in_variant(self.variant))
            }
            None => Ok(()),
        }
    }

    fn newtype_variant_seed<S: DeserializeSeed<'de>>(self, seed: S) -> Result<S::Value, DeError> {
        seed.deserialize(TableDeserializer(&self.fields))
            .map_err(|error| error.in_variant(self.variant))
    }

    fn tuple_variant<V: Visitor<'de>>(self, _len: usize, _visitor: V) -> Result<V::Value, DeError> {
        Err(<DeError as de::Error>::custom(
            "a tuple variant cannot be written as a table of fields",
        ))
    }

    fn struct_variant<V: Visitor<'de>>(
        self,
        _fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, DeError> {
        de::Deserializer::deserialize_any(TableDeserializer(&self.fields), visitor)
            .map_err(|error| error.in_variant(self.variant))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Root {
        inner: Inner,
        #[serde(default)]
        optional: Option<Inner>,
        #[serde(default)]
        motion: Option<Motion>,
    }

    #[derive(Debug, PartialEq, Deserialize)]
    #[serde(rename_all = "snake_case", deny_unknown_fields)]
    enum Motion {
        Steady,
        Pitching { amplitude: f64 },
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Inner {
        x: f64,
        #[serde(default)]
        pair: [f64; 2],
    }

    fn parse(text: &str) -> Result<Root, DeError> {
        from_table(&text.parse::<toml::Table>().expect("test input is TOML"))
    }

    #[test]
    fn integers_are_accepted_where_floats_are_expected() {
        let root = parse("[inner]\nx = 2\npair = [1, 0.5]").expect("valid");
        assert_eq!(root.inner.x, 2.0);
        assert_eq!(root.inner.pair, [1.0, 0.5]);
    }

    #[test]
    fn unknown_key_names_its_table() {
        let error = parse("[inner]\nx = 1\ny = 2").expect_err("unknown key");
        assert_eq!(error.path, ["inner"]);
        assert!(matches!(
            error.kind,
            DeErrorKind::UnknownField { ref field, expected: &["x", "pair"], variant: None }
                if field == "y"
        ));
    }

    #[test]
    fn missing_key_names_its_table() {
        let error = parse("[inner]").expect_err("missing key");
        assert_eq!(error.path, ["inner"]);
        assert!(matches!(error.kind, DeErrorKind::MissingField("x")));
    }

    #[test]
    fn wrong_type_names_the_value() {
        let error = parse("[inner]\nx = \"fast\"").expect_err("wrong type");
        assert_eq!(error.path, ["inner", "x"]);
        assert!(matches!(error.kind, DeErrorKind::Invalid(_)));
    }

    #[test]
    fn too_long_array_is_rejected() {
        let error = parse("[inner]\nx = 1\npair = [1, 2, 3]").expect_err("three items");
        assert_eq!(error.path, ["inner", "pair"]);
    }

    #[test]
    fn optional_tables_and_enum_tables_deserialize() {
        let root = parse("[inner]\nx = 1\n[optional]\nx = 2\n[motion.pitching]\namplitude = 0.2")
            .expect("valid");
        assert_eq!(root.optional.map(|inner| inner.x), Some(2.0));
        assert_eq!(root.motion, Some(Motion::Pitching { amplitude: 0.2 }));
        let root = parse("motion = \"steady\"\n[inner]\nx = 1").expect("valid");
        assert_eq!(root.motion, Some(Motion::Steady));
    }

    #[test]
    fn tagged_tables_name_their_variant_by_kind() {
        let root =
            parse("[inner]\nx = 1\n[motion]\nkind = \"pitching\"\namplitude = 0.2").expect("valid");
        assert_eq!(root.motion, Some(Motion::Pitching { amplitude: 0.2 }));
        let root = parse("[inner]\nx = 1\n[motion]\nkind = \"steady\"").expect("valid");
        assert_eq!(root.motion, Some(Motion::Steady));
    }

    #[test]
    fn errors_inside_tagged_tables_carry_the_table_path() {
        let error = parse("[inner]\nx = 1\n[motion]\nkind = \"pitching\"\namplitude = \"big\"")
            .expect_err("wrong type");
        assert_eq!(error.path, ["motion", "amplitude"]);
        let error = parse("[inner]\nx = 1\n[motion]\nkind = \"pitching\"\nperiod = 2")
            .expect_err("unknown field");
        assert_eq!(error.path, ["motion"]);
        assert!(matches!(
            error.kind,
            DeErrorKind::UnknownField { ref field, expected: &["amplitude"], variant: Some("pitching") }
                if field == "period"
        ));
        let error = parse("[inner]\nx = 1\n[motion]\nkind = \"steady\"\namplitude = 1")
            .expect_err("fields on a unit variant");
        assert_eq!(error.path, ["motion"]);
        let error =
            parse("[inner]\nx = 1\n[motion]\nkind = \"spinning\"").expect_err("unknown variant");
        assert_eq!(error.path, ["motion", "kind"]);
        let error = parse("[inner]\nx = 1\n[motion]\nkind = 3").expect_err("not a string");
        assert_eq!(error.path, ["motion", "kind"]);
        let error = parse("[inner]\nx = 1\n[motion]\nkind = \"pitching\"").expect_err("missing");
        assert_eq!(error.path, ["motion"]);
        assert!(matches!(error.kind, DeErrorKind::MissingField("amplitude")));
        let error = parse("[inner]\nx = 1\n[motion]\namplitude = 1").expect_err("no kind");
        assert_eq!(error.path, ["motion"]);
        assert!(matches!(error.kind, DeErrorKind::MissingField("kind")));
    }

    #[test]
    fn errors_inside_enum_tables_keep_their_path() {
        let error = parse("[inner]\nx = 1\n[motion.pitching]\namplitude = \"big\"")
            .expect_err("wrong type");
        assert_eq!(error.path, ["motion", "pitching", "amplitude"]);
    }
}
