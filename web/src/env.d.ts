declare module 'virtual:swathplan-wasm' {
  const gzBase64: string;
  export default gzBase64;
}
declare module '*?worker&inline' {
  const W: { new (): Worker };
  export default W;
}
