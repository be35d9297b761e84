//! The standard message types of RViz / Foxglove markers, written out with
//! their ROS definitions (comments dropped): `visualization_msgs/Marker`
//! and `MarkerArray` and what they contain (geometry_msgs' Point, Pose,
//! Quaternion, Vector3; std_msgs' ColorRGBA; builtin_interfaces' Duration;
//! sensor_msgs' CompressedImage). Field order is the CDR order;
//! `tests/suite/messages.rs` checks each against the installed packages.

use serde::{Deserialize, Serialize};

use super::std_msgs::Header;

/// `builtin_interfaces/msg/Duration`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Duration {
    pub sec: i32,
    pub nanosec: u32,
}

impl Duration {
    pub const TYPE_NAME: &'static str = "builtin_interfaces/msg/Duration";
    pub const DEFINITION: &'static str = "int32 sec\nuint32 nanosec\n";
}

/// `std_msgs/msg/ColorRGBA`: each channel in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ColorRgba {
    pub r: f32,
    pub g: f32,
    pub b: f32,
    pub a: f32,
}

impl ColorRgba {
    pub const TYPE_NAME: &'static str = "std_msgs/msg/ColorRGBA";
    pub const DEFINITION: &'static str = "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n";

    pub const fn new(r: f32, g: f32, b: f32, a: f32) -> ColorRgba {
        ColorRgba { r, g, b, a }
    }
}

/// `geometry_msgs/msg/Point`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Point {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Point {
    pub const TYPE_NAME: &'static str = "geometry_msgs/msg/Point";
    pub const DEFINITION: &'static str = "float64 x\nfloat64 y\nfloat64 z\n";
}

/// `geometry_msgs/msg/Vector3`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Vector3 {
    pub const TYPE_NAME: &'static str = "geometry_msgs/msg/Vector3";
    pub const DEFINITION: &'static str = "float64 x\nfloat64 y\nfloat64 z\n";
}

/// `geometry_msgs/msg/Quaternion` (ROS's default is the identity, w = 1;
/// `Default` here is all zeros, so use [`Quaternion::IDENTITY`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Quaternion {
    pub const TYPE_NAME: &'static str = "geometry_msgs/msg/Quaternion";
    pub const DEFINITION: &'static str = "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n";
    pub const IDENTITY: Quaternion = Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    };
}

/// `geometry_msgs/msg/Pose`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose {
    pub position: Point,
    pub orientation: Quaternion,
}

impl Pose {
    pub const TYPE_NAME: &'static str = "geometry_msgs/msg/Pose";
    pub const DEFINITION: &'static str = "Point position\nQuaternion orientation\n";
}

/// `sensor_msgs/msg/CompressedImage` (a marker's texture; unused here).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct CompressedImage {
    pub header: Header,
    pub format: String,
    pub data: Vec<u8>,
}

impl CompressedImage {
    pub const TYPE_NAME: &'static str = "sensor_msgs/msg/CompressedImage";
    pub const DEFINITION: &'static str = "std_msgs/Header header\nstring format\nuint8[] data\n";
}

/// `visualization_msgs/msg/UVCoordinate`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct UvCoordinate {
    pub u: f32,
    pub v: f32,
}

impl UvCoordinate {
    pub const TYPE_NAME: &'static str = "visualization_msgs/msg/UVCoordinate";
    pub const DEFINITION: &'static str = "float32 u\nfloat32 v\n";
}

/// `visualization_msgs/msg/MeshFile`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct MeshFile {
    pub filename: String,
    pub data: Vec<u8>,
}

impl MeshFile {
    pub const TYPE_NAME: &'static str = "visualization_msgs/msg/MeshFile";
    pub const DEFINITION: &'static str = "string filename\nuint8[] data\n";
}

/// `visualization_msgs/msg/Marker`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Marker {
    pub header: Header,
    pub ns: String,
    pub id: i32,
    #[serde(rename = "type")]
    pub kind: i32,
    pub action: i32,
    pub pose: Pose,
    pub scale: Vector3,
    pub color: ColorRgba,
    pub lifetime: Duration,
    pub frame_locked: bool,
    pub points: Vec<Point>,
    pub colors: Vec<ColorRgba>,
    pub texture_resource: String,
    pub texture: CompressedImage,
    pub uv_coordinates: Vec<UvCoordinate>,
    pub text: String,
    pub mesh_resource: String,
    pub mesh_file: MeshFile,
    pub mesh_use_embedded_materials: bool,
}

impl Marker {
    pub const ARROW: i32 = 0;
    pub const CYLINDER: i32 = 3;
    pub const LINE_STRIP: i32 = 4;
    pub const LINE_LIST: i32 = 5;
    pub const SPHERE_LIST: i32 = 7;
    pub const ADD: i32 = 0;
    pub const DELETE: i32 = 2;
    pub const DELETEALL: i32 = 3;
    pub const TYPE_NAME: &'static str = "visualization_msgs/msg/Marker";
    pub const DEFINITION: &'static str = "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\n\
        int32 CYLINDER=3\nint32 LINE_STRIP=4\nint32 LINE_LIST=5\nint32 CUBE_LIST=6\n\
        int32 SPHERE_LIST=7\nint32 POINTS=8\nint32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\n\
        int32 TRIANGLE_LIST=11\nint32 ARROW_STRIP=12\nint32 ADD=0\nint32 MODIFY=0\n\
        int32 DELETE=2\nint32 DELETEALL=3\nstd_msgs/Header header\nstring ns\nint32 id\n\
        int32 type\nint32 action\ngeometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\n\
        std_msgs/ColorRGBA color\nbuiltin_interfaces/Duration lifetime\nbool frame_locked\n\
        geometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\nstring texture_resource\n\
        sensor_msgs/CompressedImage texture\nUVCoordinate[] uv_coordinates\nstring text\n\
        string mesh_resource\nMeshFile mesh_file\nbool mesh_use_embedded_materials\n";
}

/// `visualization_msgs/msg/MarkerArray`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MarkerArray {
    pub markers: Vec<Marker>,
}

impl MarkerArray {
    pub const TYPE_NAME: &'static str = "visualization_msgs/msg/MarkerArray";
    pub const DEFINITION: &'static str = "Marker[] markers\n";
}

/// The definition of one of these types by its full name.
pub fn definition(type_name: &str) -> Option<&'static str> {
    Some(match type_name {
        Duration::TYPE_NAME => Duration::DEFINITION,
        ColorRgba::TYPE_NAME => ColorRgba::DEFINITION,
        Point::TYPE_NAME => Point::DEFINITION,
        Vector3::TYPE_NAME => Vector3::DEFINITION,
        Quaternion::TYPE_NAME => Quaternion::DEFINITION,
        Pose::TYPE_NAME => Pose::DEFINITION,
        CompressedImage::TYPE_NAME => CompressedImage::DEFINITION,
        UvCoordinate::TYPE_NAME => UvCoordinate::DEFINITION,
        MeshFile::TYPE_NAME => MeshFile::DEFINITION,
        Marker::TYPE_NAME => Marker::DEFINITION,
        MarkerArray::TYPE_NAME => MarkerArray::DEFINITION,
        _ => return None,
    })
}
